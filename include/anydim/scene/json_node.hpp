#pragma once
// Checked reading of a JSON scene file, the layer every key of a scene goes through. Every value is read
// through a JsonNode, which knows its JSON pointer (RFC 6901: "/connections/3/stiffness"), so every
// error names where it is:
//   /connections/3/stiffness: must be > 0 (got -2)
// and each object node records which of its keys were read: finish() rejects the others, so a
// misspelt key ("yuong") is an error naming the allowed keys instead of a silently ignored setting.
//
//   JsonNode root(parse_json_file("scene.json"));      // io_error / scene_error with line:column
//   double E = root["material"]["young"].positive();    // scene_error naming the path
//   int n = root["cells"].integer(1, 1 << 20);
//   std::string m = root["model"].choice({"rod", "shell", "solid"});
//   root.optional("gravity") -> std::optional<JsonNode>
//   root.finish();                                     // unknown keys of this object
// Requires anydim::json (ANYDIM_HAS_JSON); without it the header declares nothing.
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>

#include <charconv>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#if defined(ANYDIM_HAS_JSON)
#include <nlohmann/json.hpp>

namespace anydim {

/// A malformed scene: path() is the JSON pointer of the offending value ("" for the document).
class scene_error : public input_error {
public:
  scene_error(std::string path, const std::string& message)
      : input_error((path.empty() ? std::string("/") : path) + ": " + message), path_(std::move(path)) {}
  [[nodiscard]] const std::string& path() const { return path_; }

private:
  std::string path_;
};

namespace detail {
/// RFC 6901 escaping of one reference token ("~" -> "~0", "/" -> "~1").
inline std::string json_pointer_token(const std::string& key) {
  std::string out;
  for (const char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}
/// The shortest decimal that reads back as v (0.4999, not 0.49990000000000001).
inline std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
inline const char* json_type_name(const nlohmann::json& j) {
  return j.type_name();
}
} // namespace detail

/// A read-only view of one JSON value and its path; copies share the record of the keys read.
class JsonNode {
public:
  explicit JsonNode(const nlohmann::json& j, std::string path = "")
      : j_(&j), path_(std::move(path)), read_(std::make_shared<std::set<std::string>>()) {}

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const nlohmann::json& json() const { return *j_; }
  [[noreturn]] void fail(const std::string& message) const { throw scene_error(path_, message); }

  // --- objects -------------------------------------------------------------------------------------
  /// Whether this object has `key` (the key then counts as known for finish()).
  [[nodiscard]] bool has(const std::string& key) const {
    require_object();
    read_->insert(key);
    return j_->contains(key);
  }
  /// The required member `key`.
  [[nodiscard]] JsonNode operator[](const std::string& key) const {
    if (!has(key)) fail("missing key \"" + key + "\"");
    return member(key);
  }
  /// The member `key`, if present.
  [[nodiscard]] std::optional<JsonNode> optional(const std::string& key) const {
    if (!has(key)) return std::nullopt;
    return member(key);
  }
  /// Raises scene_error for the first key of this object that was never asked for, listing the
  /// keys that were.
  void finish() const {
    require_object();
    for (const auto& item : j_->items())
      if (!read_->count(item.key())) {
        std::string known;
        for (const auto& k : *read_)
          known += (known.empty() ? "" : ", ") + k;
        throw scene_error(path_ + "/" + detail::json_pointer_token(item.key()),
                          "unknown key (known here: " + (known.empty() ? std::string("none") : known) + ")");
      }
  }

  // --- arrays --------------------------------------------------------------------------------------
  [[nodiscard]] std::size_t size() const {
    require_array();
    return j_->size();
  }
  [[nodiscard]] JsonNode at(std::size_t i) const {
    require_array();
    if (i >= j_->size())
      fail("has " + std::to_string(j_->size()) + " elements, element " + std::to_string(i) + " is needed");
    return JsonNode((*j_)[i], path_ + "/" + std::to_string(i));
  }
  [[nodiscard]] std::vector<JsonNode> elements() const {
    std::vector<JsonNode> out;
    for (std::size_t i = 0; i < size(); ++i)
      out.push_back(at(i));
    return out;
  }

  // --- values --------------------------------------------------------------------------------------
  /// A finite number (JSON integers included).
  [[nodiscard]] double number() const {
    if (!j_->is_number()) fail(std::string("must be a number (got ") + detail::json_type_name(*j_) + ")");
    const double v = j_->get<double>();
    if (!std::isfinite(v)) fail("must be finite");
    return v;
  }
  /// A finite number > 0.
  [[nodiscard]] double positive() const {
    const double v = number();
    if (!(v > 0.0)) fail("must be > 0 (got " + detail::shortest(v) + ")");
    return v;
  }
  /// A finite number >= 0.
  [[nodiscard]] double non_negative() const {
    const double v = number();
    if (!(v >= 0.0)) fail("must be >= 0 (got " + detail::shortest(v) + ")");
    return v;
  }
  /// A finite number in [lo, hi].
  [[nodiscard]] double in_range(double lo, double hi) const {
    const double v = number();
    if (!(v >= lo && v <= hi))
      fail("must be in [" + detail::shortest(lo) + ", " + detail::shortest(hi) + "] (got " +
           detail::shortest(v) + ")");
    return v;
  }
  /// An integer in [lo, hi] (a JSON number without fractional part).
  [[nodiscard]] int integer(int lo, int hi) const {
    if (!j_->is_number_integer()) {
      if (j_->is_number_float()) fail("must be an integer (got " + detail::shortest(j_->get<double>()) + ")");
      fail(std::string("must be an integer (got ") + detail::json_type_name(*j_) + ")");
    }
    auto out_of_range = [&](auto v) {
      fail(detail::concat("must be in [", lo, ", ", hi, "] (got ", v, ")"));
    };
    if (j_->is_number_unsigned() && j_->get<unsigned long long>() > static_cast<unsigned long long>(hi))
      out_of_range(j_->get<unsigned long long>());
    const long long v = j_->get<long long>();
    if (v < lo || v > hi) out_of_range(v);
    return static_cast<int>(v);
  }
  [[nodiscard]] bool boolean() const {
    if (!j_->is_boolean())
      fail(std::string("must be true or false (got ") + detail::json_type_name(*j_) + ")");
    return j_->get<bool>();
  }
  [[nodiscard]] std::string string() const {
    if (!j_->is_string()) fail(std::string("must be a string (got ") + detail::json_type_name(*j_) + ")");
    return j_->get<std::string>();
  }
  /// One of the listed strings.
  [[nodiscard]] std::string choice(std::initializer_list<const char*> allowed) const {
    const std::string s = string();
    std::string list;
    for (const char* a : allowed) {
      if (s == a) return s;
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    fail("\"" + s + "\" is not one of " + list);
  }
  /// Exactly n finite numbers.
  [[nodiscard]] std::vector<double> numbers(std::size_t n) const {
    if (!j_->is_array() || j_->size() != n)
      fail(detail::concat("must be an array of ", n, " numbers (got ",
                          j_->is_array() ? std::to_string(j_->size()) + " elements"
                                         : std::string(detail::json_type_name(*j_)),
                          ")"));
    std::vector<double> v;
    for (std::size_t i = 0; i < n; ++i)
      v.push_back(at(i).number());
    return v;
  }
  [[nodiscard]] Vec3 vec3() const {
    const std::vector<double> v = numbers(3);
    return {v[0], v[1], v[2]};
  }

  /// scene_error unless this value is an object / an array.
  void require_object() const {
    if (!j_->is_object()) fail(std::string("must be an object (got ") + detail::json_type_name(*j_) + ")");
  }
  void require_array() const {
    if (!j_->is_array()) fail(std::string("must be an array (got ") + detail::json_type_name(*j_) + ")");
  }

private:
  [[nodiscard]] JsonNode member(const std::string& key) const {
    return JsonNode((*j_)[key], path_ + "/" + detail::json_pointer_token(key));
  }

  const nlohmann::json* j_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> read_;
};

/// Parses JSON text; a syntax error is a scene_error naming `source`, line and column (a number
/// beyond the double range: `source` and the number).
inline nlohmann::json parse_json_text(const std::string& text, const std::string& source = "<text>") {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const std::size_t at = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i < at; ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    throw scene_error("", detail::concat(source, ":", line, ":", col, ": invalid JSON (", e.what(), ")"));
  } catch (const nlohmann::json::exception& e) { // e.g. a number out of the double range
    throw scene_error("", detail::concat(source, ": invalid JSON (", e.what(), ")"));
  }
}

/// Reads and parses a JSON file (io_error when it cannot be read).
inline nlohmann::json parse_json_file(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) raise<io_error>("cannot open scene file \"", file, "\"");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_json_text(s.str(), file);
}

} // namespace anydim
#endif // ANYDIM_HAS_JSON
