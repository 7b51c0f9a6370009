#pragma once
// Line-oriented text reading with file:line error messages (readers of mesh/io).
#include <anydim/core/errors.hpp>
#include <anydim/mesh/simplicial_complex.hpp>

#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anydim::detail {

class TextReader {
public:
  explicit TextReader(std::string path) : path_(std::move(path)), in_(path_) {
    if (!in_) raise<io_error>(path_, ": cannot open file for reading");
  }
  /// Reads the next line (comment_char and everything after it removed when non-zero) and splits it
  /// into whitespace-separated tokens. Returns false at end of file.
  bool next(char comment_char = 0) {
    if (!std::getline(in_, line_)) return false;
    ++line_no_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    if (comment_char) {
      const auto c = line_.find(comment_char);
      if (c != std::string::npos) line_.resize(c);
    }
    tokens_.clear();
    std::string_view s(line_);
    std::size_t i = 0;
    while (i < s.size()) {
      while (i < s.size() && (s[i] == ' ' || s[i] == '\t'))
        ++i;
      std::size_t j = i;
      while (j < s.size() && s[j] != ' ' && s[j] != '\t')
        ++j;
      if (j > i) tokens_.push_back(s.substr(i, j - i));
      i = j;
    }
    return true;
  }
  /// Next line with at least one token (blank lines and comments skipped); throws at end of file.
  void next_nonempty(const char* expecting, char comment_char = 0) {
    do {
      if (!next(comment_char)) fail("unexpected end of file, expecting ", expecting);
    } while (tokens_.empty());
  }
  [[nodiscard]] const std::vector<std::string_view>& tokens() const { return tokens_; }
  [[nodiscard]] std::size_t size() const { return tokens_.size(); }
  [[nodiscard]] std::string_view token(std::size_t i) const {
    if (i >= tokens_.size()) fail("expected at least ", i + 1, " fields, found ", tokens_.size());
    return tokens_[i];
  }
  [[nodiscard]] const std::string& line() const { return line_; }
  [[nodiscard]] int line_number() const { return line_no_; }
  [[nodiscard]] const std::string& path() const { return path_; }

  [[nodiscard]] long long integer(std::size_t i) const {
    const auto t = token(i);
    long long v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size()) fail("expected an integer, found '", t, "'");
    return v;
  }
  [[nodiscard]] double real(std::size_t i) const {
    const std::string t(token(i));
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size() || t.empty()) fail("expected a number, found '", t, "'");
    return v;
  }
  template <class... A>
  [[noreturn]] void fail(A&&... a) const {
    raise<io_error>(path_, ":", line_no_, ": ", std::forward<A>(a)...);
  }

private:
  std::string path_;
  std::ifstream in_;
  std::string line_;
  int line_no_ = 0;
  std::vector<std::string_view> tokens_;
};

/// Output file that throws io_error on failure.
class TextWriter {
public:
  explicit TextWriter(std::string path) : path_(std::move(path)), out_(path_) {
    if (!out_) raise<io_error>(path_, ": cannot open file for writing");
    out_.precision(17);
  }
  std::ofstream& stream() { return out_; }
  void close() {
    out_.close();
    if (!out_) raise<io_error>(path_, ": write failed");
  }
  ~TextWriter() = default;

private:
  std::string path_;
  std::ofstream out_;
};

inline const std::vector<Vec3>& checked_positions(const SimplicialComplex& c, std::span<const Vec3> positions,
                                                  std::vector<Vec3>& storage, const std::string& path) {
  if (positions.empty()) return c.positions();
  if (static_cast<int>(positions.size()) != c.vertex_count())
    raise<io_error>(path, ": ", positions.size(), " positions given for ", c.vertex_count(), " vertices");
  storage.assign(positions.begin(), positions.end());
  return storage;
}

} // namespace anydim::detail
