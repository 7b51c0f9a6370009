#pragma once
// ParaView data collection (.pvd): one DataSet per frame, so that ParaView opens a whole run as one
// time series.
//
//   PvdWriter pvd(dir, "run");              // DIR/run.pvd, an empty collection, written at once
//   pvd.add(t, "frames/run_0000.vtu");      // appends a DataSet, rewrites DIR/run.pvd
//
// Contract: the constructor creates DIR (and parents) if needed and starts a new collection (an
// existing DIR/<name>.pvd is replaced). add(time, file) records DataSet timestep="time" (the shortest
// decimal that reads back to the same double) file="file" (relative to DIR, as ParaView resolves it;
// not empty, not absolute) and rewrites the whole .pvd: the text goes to DIR/<name>.pvd.tmp, is
// flushed and closed, then std::filesystem::rename replaces DIR/<name>.pvd with it. The rename is
// atomic on POSIX file systems, so a reader (or a run killed between or during frames) always sees a
// complete, valid XML collection: the previous one or the new one. (It is not synced to disk: a power
// loss may still lose the last entries.) Errors are io_error naming the file. The time must be finite;
// entries keep the order of the calls (ParaView sorts by timestep). '&', '<', '>' and '"' in file names
// are written as XML entities.
//
// Resuming a run (PvdWriter(dir, name, PvdWriter::Resume{t})): the existing DIR/<name>.pvd is read
// back, its DataSets with timestep < t are kept in their order and the later ones dropped (frames of
// the run past the point it resumes from, which the resumed run writes again), and the collection is
// rewritten at once; a missing file starts an empty collection. A file that is not a collection as
// written here (no </VTKFile>, a DataSet without timestep or file, a timestep that is not a number)
// is an io_error naming the file and the entry.
//
// Format (VTK File Formats, Kitware, VTK User's Guide; ParaView's collection reader):
//   <?xml version="1.0"?>
//   <VTKFile type="Collection" version="0.1">
//   <Collection>
//   <DataSet timestep="0.5" group="" part="0" file="frames/run_0001.vtu"/>
//   </Collection>
//   </VTKFile>
#include <anydim/core/errors.hpp>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace anydim {

class PvdWriter {
public:
  PvdWriter(const std::filesystem::path& dir, const std::string& name)
      : path_(dir / (name + ".pvd")), tmp_(dir / (name + ".pvd.tmp")) {
    prepare(dir, name);
    write();
  }

  /// See the header comment: continue DIR/<name>.pvd, keeping the DataSets with timestep < before.
  struct Resume {
    double before;
  };
  PvdWriter(const std::filesystem::path& dir, const std::string& name, Resume resume)
      : path_(dir / (name + ".pvd")), tmp_(dir / (name + ".pvd.tmp")) {
    prepare(dir, name);
    std::error_code ec;
    if (std::filesystem::exists(path_, ec))
      for (auto& e : read_entries())
        if (e.first < resume.before) entries_.push_back(std::move(e));
    write();
  }

  /// Appends DataSet timestep="time" file="relative_file" and rewrites the collection atomically.
  void add(double time, const std::string& relative_file) {
    if (!std::isfinite(time)) raise<io_error>(path_.string(), ": PvdWriter::add: time is not finite");
    if (relative_file.empty() || std::filesystem::path(relative_file).is_absolute())
      raise<io_error>(path_.string(), ": PvdWriter::add: '", relative_file,
                      "' is not a relative path (the collection's files are relative to its directory)");
    entries_.emplace_back(time, relative_file);
    try {
      write();
    } catch (...) {
      entries_.pop_back(); // the .pvd on disk still has the previous entries
      throw;
    }
  }

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::size_t size() const { return entries_.size(); }
  /// The DataSets listed so far: (timestep, file).
  [[nodiscard]] const std::vector<std::pair<double, std::string>>& entries() const { return entries_; }

private:
  /// Checks the collection name and creates its directory.
  void prepare(const std::filesystem::path& dir, const std::string& name) const {
    if (name.empty() || name.find('/') != std::string::npos)
      raise<io_error>(path_.string(), ": PvdWriter: the collection name '", name,
                      "' must be a plain file name");
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) raise<io_error>(dir.string(), ": cannot create the directory (", ec.message(), ")");
  }
  static std::string shortest(double t) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, t);
    return std::string(buf, r.ptr);
  }
  static std::string escaped(const std::string& s) {
    std::string out;
    for (char ch : s) {
      switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += ch;
      }
    }
    return out;
  }

  static std::string unescaped(const std::string& s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s[i] == '&') {
        bool done = false;
        for (const auto& [ent, ch] :
             {std::pair<const char*, char>{"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}})
          if (s.compare(i, std::char_traits<char>::length(ent), ent) == 0) {
            out += ch;
            i += std::char_traits<char>::length(ent) - 1;
            done = true;
            break;
          }
        if (done) continue;
      }
      out += s[i];
    }
    return out;
  }

  /// The DataSets of the existing collection (resume).
  [[nodiscard]] std::vector<std::pair<double, std::string>> read_entries() const {
    std::ifstream in(path_, std::ios::binary);
    if (!in) raise<io_error>(path_.string(), ": cannot open the collection to resume it");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find("</VTKFile>") == std::string::npos)
      raise<io_error>(path_.string(), ": not a complete VTK collection (no </VTKFile>)");
    std::vector<std::pair<double, std::string>> out;
    for (std::size_t at = 0; (at = text.find("<DataSet", at)) != std::string::npos;) {
      const std::size_t end = text.find("/>", at);
      if (end == std::string::npos)
        raise<io_error>(path_.string(), ": DataSet ", out.size(), " is not closed");
      const std::string tag = text.substr(at, end - at);
      at = end;
      auto attr = [&](const std::string& key) {
        const std::size_t p = tag.find(" " + key + "=\"");
        const std::size_t b = p + key.size() + 3;
        const std::size_t q = p == std::string::npos ? p : tag.find('"', b);
        if (q == std::string::npos)
          raise<io_error>(path_.string(), ": DataSet ", out.size(), " has no ", key, " attribute");
        return tag.substr(b, q - b);
      };
      const std::string ts = attr("timestep");
      double t = 0;
      const auto r = std::from_chars(ts.data(), ts.data() + ts.size(), t);
      if (r.ec != std::errc() || r.ptr != ts.data() + ts.size() || !std::isfinite(t))
        raise<io_error>(path_.string(), ": DataSet ", out.size(), " has timestep \"", ts, "\", not a number");
      out.emplace_back(t, unescaped(attr("file")));
    }
    return out;
  }

  void write() const {
    {
      std::ofstream o(tmp_, std::ios::binary | std::ios::trunc);
      if (!o) raise<io_error>(tmp_.string(), ": cannot open file for writing");
      o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
      for (const auto& [t, f] : entries_)
        o << "<DataSet timestep=\"" << shortest(t) << "\" group=\"\" part=\"0\" file=\"" << escaped(f)
          << "\"/>\n";
      o << "</Collection>\n</VTKFile>\n";
      o.flush();
      o.close();
      if (!o) raise<io_error>(tmp_.string(), ": write failed");
    }
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec)
      raise<io_error>(path_.string(), ": cannot replace it with ", tmp_.string(), " (", ec.message(), ")");
  }

  std::filesystem::path path_, tmp_;
  std::vector<std::pair<double, std::string>> entries_;
};

} // namespace anydim
