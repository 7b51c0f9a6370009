#pragma once
// Binary VTK XML UnstructuredGrid (.vtu) frames for ParaView: the cells and default cell data of
// write_vtu (vtu.hpp), stored as raw appended binary, zlib-compressed by default.
//
//   std::vector<VtuCell> vtu_cells(const SimplicialComplex&);   // the written cell order
//   void write_vtu_appended(path, const SimplicialComplex&, const std::vector<VertexField>& point_fields,
//                           const std::vector<VtuCellField>& cell_fields, std::span<const Vec3> positions =
//                           {}, VtuEncoding enc = {});
//   VtuFrame read_vtu_appended(path);                            // reads what write_vtu_appended writes
//
// Contract.
// - Cells: the exported_simplices of every dimension, VTK_LINE (3), VTK_TRIANGLE (5), VTK_TETRA (10),
//   in the order vtu_cells returns: every exported edge by ascending id, then every exported triangle,
//   then every tet (the order of write_vtu). A VtuCellField has `components` values per cell in that
//   order, cell-major; build per-cell fields (e.g. "component") by walking vtu_cells(c).
// - Cell data: "dimension" (K), "model" (K when tagged, 0 untagged), "material" (-1 untagged) as Int32,
//   then the caller's CellFields as Float64. Point data: the VertexFields as Float64. Points Float64,
//   connectivity and offsets Int64, types UInt8. The material table is FieldData (Float64, numbers
//   only, as in write_vtu). Field names must be non-empty, without " < > & ' or control characters, and
//   unique within point data and within cell data ("dimension", "model", "material" are taken).
//   Positions and field values must be finite; any number of components >= 1.
// - Encoding: VtuEncoding{.compress = true (default), .level = 6 (zlib, -1..9), .block_size = 32768};
//   compression needs zlib (ANYDIM_HAS_ZLIB, the anydim::zlib target). Without it, writing or reading
//   a compressed file raises io_error saying so; uncompressed (VtuEncoding{.compress = false}) works
//   everywhere. The byte order is the machine's; the reader rejects a file of the other byte order.
// - Binary is lossless: every double reads back bit for bit.
// - read_vtu_appended reads files of this layout (raw appended data, header_type UInt32 or UInt64,
//   no compressor or vtkZLibDataCompressor, one Piece of lines, triangles and tets, any numeric
//   DataArray type) and raises io_error naming the file and the array for anything else: a missing
//   array, a truncated block, an inconsistent block header, a zlib failure, an out-of-range vertex id.
//   It never reads outside the file, and allocates at most what the file's blocks can inflate to.
// - <zlib.h> is included under ANYDIM_HAS_ZLIB, so this header is not in the mesh umbrella
//   (<anydim/mesh.hpp>, which the precompiled header includes): include it directly.
//
// Format (VTK File Formats, Kitware, VTK User's Guide, "XML File Formats"): the XML part declares each
// DataArray with format="appended" offset="N"; after `<AppendedData encoding="raw">`, whitespace and
// one '_' follow the arrays' bytes, N counted from the byte after the '_'. header_type="UInt64": an
// uncompressed array is [UInt64 byte count][bytes]; a compressed one (compressor=
// "vtkZLibDataCompressor") is the header [UInt64 number of blocks, uncompressed block size,
// uncompressed size of the last block (0 when it is full), compressed size of each block] followed by
// the blocks, each compressed separately by zlib (compress2).
#include <anydim/core/dimension.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/mesh/io/detail/text.hpp>
#include <anydim/mesh/io/vtu.hpp>
#include <anydim/mesh/simplicial_complex.hpp>
#include <anydim/mesh/topology.hpp>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#if defined(ANYDIM_HAS_ZLIB)
#include <zlib.h>
#endif

namespace anydim {

/// A per-cell field: `components` values per cell, cell-major, in the order of vtu_cells -- the
/// same shape as a per-vertex field (vtu.hpp's VertexField, scalar / vector). (Not "CellField": that
/// is the grid module's cell-centred Form, grid/mac.hpp.)
using VtuCellField = VertexField;

/// How write_vtu_appended stores the arrays.
struct VtuEncoding {
  bool compress = true;           // vtkZLibDataCompressor (needs ANYDIM_HAS_ZLIB)
  int level = 6;                  // zlib level, -1 (zlib's default) or 0..9
  std::size_t block_size = 32768; // uncompressed bytes per zlib block, 1 .. 2^30
};

/// One written cell: the simplex dimension K and its id in the complex.
struct VtuCell {
  int dimension = 0;
  int id = 0;
  friend bool operator==(const VtuCell&, const VtuCell&) = default;
};

/// The cells write_vtu and write_vtu_appended write, in their order: exported edges, triangles, tets.
inline std::vector<VtuCell> vtu_cells(const SimplicialComplex& c) {
  std::vector<VtuCell> out;
  for (int id : exported_simplices<1>(c))
    out.push_back({1, id});
  for (int id : exported_simplices<2>(c))
    out.push_back({2, id});
  for (int id : exported_simplices<3>(c))
    out.push_back({3, id});
  return out;
}

/// What read_vtu_appended returns.
struct VtuFrame {
  SimplicialComplex mesh;                // the written positions, cells (tagged by "material"), materials
  std::vector<VtuCell> cells;            // the file's cells in file order, as (K, id in mesh)
  std::vector<VertexField> point_fields; // every PointData array, as doubles
  std::vector<VtuCellField> cell_fields; // every CellData array ("dimension", "model", "material" too)
  bool compressed = false;

  [[nodiscard]] const VertexField& point_field(const std::string& name) const {
    for (const auto& f : point_fields)
      if (f.name == name) return f;
    raise<io_error>("read_vtu_appended: no point field named '", name, "'");
  }
  [[nodiscard]] const VtuCellField& cell_field(const std::string& name) const {
    for (const auto& f : cell_fields)
      if (f.name == name) return f;
    raise<io_error>("read_vtu_appended: no cell field named '", name, "'");
  }
};

namespace detail {

inline const char* vtu_native_byte_order() {
  return std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";
}

inline void vtu_check_name(const std::string& path, const char* what, const std::string& name) {
  if (name.empty()) raise<io_error>(path, ": ", what, " with an empty name");
  for (char ch : name)
    if (ch == '"' || ch == '<' || ch == '>' || ch == '&' || ch == '\'' ||
        static_cast<unsigned char>(ch) < 0x20)
      raise<io_error>(path, ": ", what, " '", name, "': the name has a character (\" < > & ' or control) ",
                      "that is not written into XML attributes");
}

template <class Field>
void vtu_check_fields(const std::string& path, const char* what, const std::vector<Field>& fields,
                      std::size_t count, std::set<std::string> taken) {
  for (const auto& f : fields) {
    vtu_check_name(path, what, f.name);
    if (!taken.insert(f.name).second) raise<io_error>(path, ": ", what, " name '", f.name, "' is used twice");
    if (f.components < 1)
      raise<io_error>(path, ": ", what, " '", f.name, "' has ", f.components, " components");
    if (f.values.size() != static_cast<std::size_t>(f.components) * count)
      raise<io_error>(path, ": ", what, " '", f.name, "' has ", f.values.size(), " values for ", count, " x ",
                      f.components, " components");
    for (std::size_t i = 0; i < f.values.size(); ++i)
      if (!std::isfinite(f.values[i]))
        raise<io_error>(path, ": ", what, " '", f.name, "' has a non-finite value at index ", i);
  }
}

/// The bytes after '_' of <AppendedData>: each add() appends one array and returns its offset.
class VtuAppendedBlob {
public:
  VtuAppendedBlob(std::string path, const VtuEncoding& enc) : path_(std::move(path)), enc_(enc) {
    if (enc.block_size < 1 || enc.block_size > (std::size_t{1} << 30))
      raise<io_error>(path_, ": VtuEncoding::block_size ", enc.block_size, " is not in [1, 2^30]");
    if (enc.level < -1 || enc.level > 9)
      raise<io_error>(path_, ": VtuEncoding::level ", enc.level, " is not in [-1, 9]");
#if !defined(ANYDIM_HAS_ZLIB)
    if (enc.compress)
      raise<io_error>(path_, ": compressed VTU needs zlib, and anydim was built without it (ANYDIM_HAS_ZLIB "
                             "unset: link anydim::zlib, or write VtuEncoding{.compress = false})");
#endif
  }

  template <class T>
  std::uint64_t add(std::span<const T> v) {
    static_assert(std::is_arithmetic_v<T>);
    const std::uint64_t offset = bytes_.size();
    const std::size_t n = v.size() * sizeof(T);
    const char* data = reinterpret_cast<const char*>(v.data());
    if (!enc_.compress) {
      put(static_cast<std::uint64_t>(n));
      bytes_.append(data, n);
      return offset;
    }
#if defined(ANYDIM_HAS_ZLIB)
    const std::size_t bs = enc_.block_size, nblocks = (n + bs - 1) / bs;
    put(static_cast<std::uint64_t>(nblocks));
    put(static_cast<std::uint64_t>(bs));
    put(static_cast<std::uint64_t>(n % bs));
    const std::size_t sizes_at = bytes_.size();
    bytes_.append(8 * nblocks, '\0');
    std::string block(compressBound(static_cast<uLong>(bs)), '\0');
    for (std::size_t b = 0; b < nblocks; ++b) {
      const std::size_t len = std::min(bs, n - b * bs);
      uLongf clen = static_cast<uLongf>(block.size());
      const int r =
          compress2(reinterpret_cast<Bytef*>(block.data()), &clen,
                    reinterpret_cast<const Bytef*>(data + b * bs), static_cast<uLong>(len), enc_.level);
      if (r != Z_OK) raise<io_error>(path_, ": zlib compress2 failed (", zError(r), ")");
      const auto c64 = static_cast<std::uint64_t>(clen);
      std::memcpy(bytes_.data() + sizes_at + 8 * b, &c64, 8);
      bytes_.append(block.data(), clen);
    }
#endif
    return offset;
  }
  [[nodiscard]] const std::string& bytes() const {
    return bytes_;
  }

private:
  void put(std::uint64_t x) {
    bytes_.append(reinterpret_cast<const char*>(&x), 8);
  }
  std::string path_;
  VtuEncoding enc_;
  std::string bytes_;
};

} // namespace detail

inline void write_vtu_appended(const std::string& path, const SimplicialComplex& c,
                               const std::vector<VertexField>& point_fields,
                               const std::vector<VtuCellField>& cell_fields,
                               std::span<const Vec3> positions = {}, VtuEncoding enc = {}) {
  std::vector<Vec3> storage;
  const auto& x = detail::checked_positions(c, positions, storage, path);
  for (std::size_t v = 0; v < x.size(); ++v)
    if (!x[v].allFinite()) raise<io_error>(path, ": position of vertex ", v, " is not finite");
  const auto cells = vtu_cells(c);
  detail::vtu_check_fields(path, "point field", point_fields, x.size(), {});
  detail::vtu_check_fields(path, "cell field", cell_fields, cells.size(), {"dimension", "model", "material"});
  detail::VtuAppendedBlob blob(path, enc);

  std::ostringstream o;
  auto array = [&o](const char* type, const std::string& name, int components, std::uint64_t offset,
                    std::size_t tuples = 0) {
    o << "<DataArray type=\"" << type << "\" Name=\"" << name << "\" NumberOfComponents=\"" << components
      << '"';
    if (tuples) o << " NumberOfTuples=\"" << tuples << '"';
    o << " format=\"appended\" offset=\"" << offset << "\"/>\n";
  };
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\""
    << detail::vtu_native_byte_order() << "\" header_type=\"UInt64\"";
  if (enc.compress) o << " compressor=\"vtkZLibDataCompressor\"";
  o << ">\n<UnstructuredGrid>\n";
  if (c.material_count() > 0) {
    const auto nm = static_cast<std::size_t>(c.material_count());
    o << "<FieldData>\n";
    std::vector<double> col;
    for (const auto& mc : detail::material_columns) {
      col.clear();
      for (const auto& m : c.material_table())
        col.push_back(m.*mc.member);
      array("Float64", mc.name, 1, blob.add(std::span<const double>(col)), nm);
    }
    col.clear();
    for (const auto& m : c.material_table())
      col.insert(col.end(), {m.rod_radii[0], m.rod_radii[1]});
    array("Float64", "material_rod_radii", 2, blob.add(std::span<const double>(col)), nm);
    o << "</FieldData>\n";
  }
  o << "<Piece NumberOfPoints=\"" << x.size() << "\" NumberOfCells=\"" << cells.size() << "\">\n<Points>\n";
  {
    std::vector<double> p;
    p.reserve(3 * x.size());
    for (const auto& v : x)
      p.insert(p.end(), {v[0], v[1], v[2]});
    array("Float64", "Points", 3, blob.add(std::span<const double>(p)));
  }
  o << "</Points>\n<Cells>\n";
  {
    std::vector<std::int64_t> conn, offs;
    std::vector<std::uint8_t> types;
    std::vector<std::int32_t> dim, model, mat;
    for (const auto& cell : cells) {
      const int K = cell.dimension, id = cell.id; // not a structured binding: the lambda captures id
      auto one = [&]<int D>(std::integral_constant<int, D>) {
        for (int v : c.simplex<D>(id))
          conn.push_back(v);
        model.push_back(c.is_tagged<D>(id) ? D : 0);
        mat.push_back(c.material<D>(id));
      };
      with_simplex_dimension(K, one);
      offs.push_back(static_cast<std::int64_t>(conn.size()));
      types.push_back(static_cast<std::uint8_t>(detail::vtk_cell_type(K)));
      dim.push_back(K);
    }
    array("Int64", "connectivity", 1, blob.add(std::span<const std::int64_t>(conn)));
    array("Int64", "offsets", 1, blob.add(std::span<const std::int64_t>(offs)));
    array("UInt8", "types", 1, blob.add(std::span<const std::uint8_t>(types)));
    o << "</Cells>\n<CellData Scalars=\"material\">\n";
    array("Int32", "dimension", 1, blob.add(std::span<const std::int32_t>(dim)));
    array("Int32", "model", 1, blob.add(std::span<const std::int32_t>(model)));
    array("Int32", "material", 1, blob.add(std::span<const std::int32_t>(mat)));
  }
  for (const auto& f : cell_fields)
    array("Float64", f.name, f.components, blob.add(std::span<const double>(f.values)));
  o << "</CellData>\n<PointData>\n";
  for (const auto& f : point_fields)
    array("Float64", f.name, f.components, blob.add(std::span<const double>(f.values)));
  o << "</PointData>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_";

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) raise<io_error>(path, ": cannot open file for writing");
  const std::string head = o.str();
  out.write(head.data(), static_cast<std::streamsize>(head.size()));
  out.write(blob.bytes().data(), static_cast<std::streamsize>(blob.bytes().size()));
  out << "\n</AppendedData>\n</VTKFile>\n";
  out.close();
  if (!out) raise<io_error>(path, ": write failed");
}

namespace detail {

/// One XML start tag: its element name and attributes (what write_vtu_appended writes; no entities).
struct VtuXmlTag {
  std::string name;
  std::map<std::string, std::string> attr;
  [[nodiscard]] const std::string* get(const std::string& key) const {
    const auto it = attr.find(key);
    return it == attr.end() ? nullptr : &it->second;
  }
};

inline VtuXmlTag vtu_parse_tag(const std::string& path, std::string_view body) {
  auto space = [](char ch) { return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r'; };
  if (!body.empty() && body.back() == '/') body.remove_suffix(1);
  VtuXmlTag t;
  std::size_t i = 0;
  while (i < body.size() && !space(body[i]))
    ++i;
  t.name = std::string(body.substr(0, i));
  while (true) {
    while (i < body.size() && space(body[i]))
      ++i;
    if (i >= body.size()) break;
    const std::size_t k = i;
    while (i < body.size() && body[i] != '=' && !space(body[i]))
      ++i;
    const std::string key(body.substr(k, i - k));
    while (i < body.size() && space(body[i]))
      ++i;
    if (i >= body.size() || body[i] != '=')
      raise<io_error>(path, ": malformed attribute '", key, "' in <", t.name, ">");
    ++i;
    while (i < body.size() && space(body[i]))
      ++i;
    if (i >= body.size() || (body[i] != '"' && body[i] != '\''))
      raise<io_error>(path, ": attribute '", key, "' of <", t.name, "> is not quoted");
    const char q = body[i];
    const std::size_t end = body.find(q, i + 1);
    if (end == std::string_view::npos)
      raise<io_error>(path, ": unterminated attribute '", key, "' in <", t.name, ">");
    t.attr[key] = std::string(body.substr(i + 1, end - i - 1));
    i = end + 1;
  }
  return t;
}

inline std::uint64_t vtu_parse_count(const std::string& path, const std::string& what, const std::string& s,
                                     std::uint64_t max) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || s.empty() || v > max)
    raise<io_error>(path, ": ", what, " '", s, "' is not an integer in [0, ", max, "]");
  return v;
}

/// Byte size of a VTK DataArray type; 0 when unsupported.
inline std::size_t vtu_type_size(const std::string& type) {
  if (type == "Int8" || type == "UInt8") return 1;
  if (type == "Int16" || type == "UInt16") return 2;
  if (type == "Int32" || type == "UInt32" || type == "Float32") return 4;
  if (type == "Int64" || type == "UInt64" || type == "Float64") return 8;
  return 0;
}

struct VtuArrayRef {
  std::string section, name, type;
  int components = 1;
  std::uint64_t tuples = 0; // NumberOfTuples (FieldData)
  std::uint64_t offset = 0;
};

/// A read .vtu: the XML part parsed, the appended bytes kept; decode() inflates one array.
class VtuAppendedFile {
public:
  explicit VtuAppendedFile(std::string path) : path_(std::move(path)) {
    std::ifstream in(path_, std::ios::binary);
    if (!in) raise<io_error>(path_, ": cannot open file for reading");
    s_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) raise<io_error>(path_, ": read failed");
    const std::size_t ap = s_.find("<AppendedData");
    if (ap == std::string::npos)
      raise<io_error>(path_, ": no <AppendedData> section (truncated, or not an appended VTU file; ASCII ",
                      "VTU files are read by read_vtu)");
    parse_xml(ap);
    const std::size_t gt = s_.find('>', ap);
    if (gt == std::string::npos) raise<io_error>(path_, ": truncated <AppendedData> tag");
    const auto tag = vtu_parse_tag(path_, std::string_view(s_).substr(ap + 1, gt - ap - 1));
    const auto* enc = tag.get("encoding");
    if (!enc || *enc != "raw")
      raise<io_error>(path_, ": <AppendedData> encoding is '", enc ? *enc : "", "' (only raw is read)");
    std::size_t u = gt + 1;
    while (u < s_.size() && (s_[u] == ' ' || s_[u] == '\t' || s_[u] == '\n' || s_[u] == '\r'))
      ++u;
    if (u >= s_.size() || s_[u] != '_')
      raise<io_error>(path_, ": <AppendedData> does not start with '_' (truncated or not raw)");
    base_ = u + 1;
    std::size_t e = s_.size(); // the file ends with </VTKFile> (a cut-off file does not)
    while (e > base_ && (s_[e - 1] == ' ' || s_[e - 1] == '\t' || s_[e - 1] == '\n' || s_[e - 1] == '\r'))
      --e;
    if (e < base_ + 10 || std::string_view(s_).substr(e - 10, 10) != "</VTKFile>")
      raise<io_error>(path_, ": truncated file (it does not end with </VTKFile>)");
  }

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] bool compressed() const { return compressed_; }
  [[nodiscard]] std::uint64_t points() const { return points_; }
  [[nodiscard]] std::uint64_t cells() const { return cells_; }
  [[nodiscard]] const std::vector<VtuArrayRef>& arrays() const { return arrays_; }
  [[nodiscard]] const VtuArrayRef* find(const std::string& section, const std::string& name) const {
    for (const auto& a : arrays_)
      if (a.section == section && a.name == name) return &a;
    return nullptr;
  }

  /// The array's `count` values (tuples x components) converted to T; io_error for any inconsistency.
  template <class T>
  std::vector<T> values(const VtuArrayRef& a, std::uint64_t count) const {
    const std::size_t es = vtu_type_size(a.type);
    if (es == 0) fail(a, "unsupported DataArray type '", a.type, "'");
    if (std::is_integral_v<T> && a.type.starts_with("Float"))
      fail(a, "has type ", a.type, " where an integer type is needed");
    if (count > std::numeric_limits<std::uint64_t>::max() / es) fail(a, "has too many values (", count, ")");
    const std::string bytes = decode(a, count * es);
    std::vector<T> out(static_cast<std::size_t>(count));
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i] = convert<T>(a.type, bytes.data() + i * es);
    return out;
  }

  template <class... A>
  [[noreturn]] void fail(const VtuArrayRef& a, A&&... msg) const {
    raise<io_error>(path_, ": array '", a.name, "' (", a.section, "): ", std::forward<A>(msg)...);
  }

private:
  void parse_xml(std::size_t end) {
    std::string section;
    bool vtkfile = false, piece = false;
    std::size_t pos = 0;
    while (true) {
      const std::size_t lt = s_.find('<', pos);
      if (lt == std::string::npos || lt >= end) break;
      const std::size_t gt = s_.find('>', lt);
      if (gt == std::string::npos || gt >= end) raise<io_error>(path_, ": unterminated XML tag");
      pos = gt + 1;
      const std::string_view body = std::string_view(s_).substr(lt + 1, gt - lt - 1);
      if (body.empty() || body[0] == '?' || body[0] == '!') continue;
      if (body[0] == '/') {
        section.clear();
        continue;
      }
      const auto t = vtu_parse_tag(path_, body);
      if (t.name == "VTKFile") {
        vtkfile = true;
        const auto* type = t.get("type");
        if (!type || *type != "UnstructuredGrid")
          raise<io_error>(path_, ": VTKFile type is '", type ? *type : "", "', not UnstructuredGrid");
        const auto* bo = t.get("byte_order");
        if (!bo || *bo != vtu_native_byte_order())
          raise<io_error>(path_, ": byte_order '", bo ? *bo : "", "' is not this machine's (",
                          vtu_native_byte_order(), ")");
        const auto* ht = t.get("header_type");
        if (!ht || *ht == "UInt32")
          header_ = 4;
        else if (*ht == "UInt64")
          header_ = 8;
        else
          raise<io_error>(path_, ": header_type '", *ht, "' (UInt32 or UInt64)");
        if (const auto* comp = t.get("compressor")) {
          if (*comp != "vtkZLibDataCompressor")
            raise<io_error>(path_, ": compressor '", *comp, "' is not supported (vtkZLibDataCompressor)");
          compressed_ = true;
        }
      } else if (t.name == "Piece") {
        if (piece) raise<io_error>(path_, ": more than one <Piece> (one is read)");
        piece = true;
        const auto* np = t.get("NumberOfPoints");
        const auto* nc = t.get("NumberOfCells");
        if (!np || !nc) raise<io_error>(path_, ": <Piece> without NumberOfPoints / NumberOfCells");
        constexpr auto imax = static_cast<std::uint64_t>(std::numeric_limits<int>::max());
        points_ = vtu_parse_count(path_, "NumberOfPoints", *np, imax);
        cells_ = vtu_parse_count(path_, "NumberOfCells", *nc, imax);
      } else if (t.name == "DataArray") {
        VtuArrayRef a;
        a.section = section;
        if (const auto* n = t.get("Name")) a.name = *n;
        if (const auto* ty = t.get("type")) a.type = *ty;
        const auto* fmt = t.get("format");
        if (!fmt || *fmt != "appended")
          fail(a, "format is '", fmt ? *fmt : "", "' (only appended arrays are read)");
        if (const auto* nc = t.get("NumberOfComponents"))
          a.components = static_cast<int>(vtu_parse_count(path_, "NumberOfComponents", *nc, 1024));
        if (a.components < 1) fail(a, "has 0 components");
        if (const auto* nt = t.get("NumberOfTuples"))
          a.tuples = vtu_parse_count(path_, "NumberOfTuples", *nt, std::numeric_limits<int>::max());
        const auto* off = t.get("offset");
        if (!off) fail(a, "has no offset");
        a.offset = vtu_parse_count(path_, "offset", *off, std::numeric_limits<std::uint64_t>::max());
        arrays_.push_back(std::move(a));
      } else {
        section = t.name;
      }
    }
    if (!vtkfile) raise<io_error>(path_, ": not a VTK XML file (no <VTKFile> tag)");
    if (!piece) raise<io_error>(path_, ": no <Piece>");
#if !defined(ANYDIM_HAS_ZLIB)
    if (compressed_)
      raise<io_error>(path_,
                      ": the file is zlib-compressed and anydim was built without zlib (ANYDIM_HAS_ZLIB "
                      "unset: link anydim::zlib)");
#endif
  }

  [[nodiscard]] std::uint64_t header_int(const VtuArrayRef& a, std::size_t at, const char* what) const {
    if (at > s_.size() || s_.size() - at < header_)
      fail(a, "truncated block header (", what, " past the end of the file)");
    if (header_ == 8) {
      std::uint64_t v = 0;
      std::memcpy(&v, s_.data() + at, 8);
      return v;
    }
    std::uint32_t v = 0;
    std::memcpy(&v, s_.data() + at, 4);
    return v;
  }

  /// The array's uncompressed bytes, which must be `expected` many.
  [[nodiscard]] std::string decode(const VtuArrayRef& a, std::uint64_t expected) const {
    if (a.offset > s_.size() - base_)
      fail(a, "offset ", a.offset, " is past the end of the file (truncated)");
    const std::size_t p = base_ + static_cast<std::size_t>(a.offset);
    const std::size_t room = s_.size() - p; // bytes from the array's start to the end of the file
    if (!compressed_) {
      const std::uint64_t n = header_int(a, p, "byte count");
      if (n != expected) fail(a, "bad header: ", n, " bytes where ", expected, " are expected");
      if (n > room - header_) fail(a, "truncated block: ", n, " bytes announced, ", room - header_, " left");
      return s_.substr(p + header_, static_cast<std::size_t>(n));
    }
    const std::uint64_t nb = header_int(a, p, "number of blocks");
    const std::uint64_t bs = header_int(a, p + header_, "block size");
    const std::uint64_t last = header_int(a, p + 2 * header_, "last block size");
    if (nb > room / header_)
      fail(a, "bad header: ", nb, " blocks announced in ", room, " bytes (truncated?)");
    const std::uint64_t want_nb = expected == 0 ? 0 : bs == 0 ? 0 : (expected - 1) / bs + 1;
    const std::uint64_t last_full = last == 0 ? bs : last;
    if (expected > 0 && (bs == 0 || nb != want_nb || last > bs || (nb - 1) * bs + last_full != expected))
      fail(a, "bad header: ", nb, " blocks of ", bs, " bytes, last ", last, ", for ", expected,
           " uncompressed bytes");
    if (expected == 0 && nb != 0) fail(a, "bad header: ", nb, " blocks for an empty array");
    std::size_t q = p + 3 * header_ + static_cast<std::size_t>(nb) * header_;
    if (q > s_.size()) fail(a, "truncated block header (block sizes past the end of the file)");
    std::string out;
#if defined(ANYDIM_HAS_ZLIB)
    for (std::uint64_t b = 0; b < nb; ++b) {
      const std::uint64_t cs = header_int(a, p + (3 + static_cast<std::size_t>(b)) * header_, "block size");
      const std::uint64_t us = b + 1 == nb ? last_full : bs;
      if (cs > s_.size() - q)
        fail(a, "truncated block ", b, ": ", cs, " compressed bytes announced, ", s_.size() - q, " left");
      if (us > 1100 * cs + 64 || cs > std::numeric_limits<uLong>::max() ||
          us > std::numeric_limits<uLong>::max())
        fail(a, "bad header: block ", b, " cannot inflate ", cs, " bytes to ", us);
      const std::size_t at = out.size();
      out.resize(at + static_cast<std::size_t>(us));
      uLongf dlen = static_cast<uLongf>(us);
      const int r = uncompress(reinterpret_cast<Bytef*>(out.data() + at), &dlen,
                               reinterpret_cast<const Bytef*>(s_.data() + q), static_cast<uLong>(cs));
      if (r != Z_OK || dlen != us)
        fail(a, "zlib failure in block ", b, " (", r != Z_OK ? zError(r) : "wrong inflated size", ")");
      q += static_cast<std::size_t>(cs);
    }
#endif
    return out;
  }

  template <class T>
  static T convert(const std::string& type, const char* p) {
    auto get = [p]<class S>(S) {
      S v{};
      std::memcpy(&v, p, sizeof(S));
      return static_cast<T>(v);
    };
    if (type == "Float64") return get(double{});
    if (type == "Float32") return get(float{});
    if (type == "Int8") return get(std::int8_t{});
    if (type == "UInt8") return get(std::uint8_t{});
    if (type == "Int16") return get(std::int16_t{});
    if (type == "UInt16") return get(std::uint16_t{});
    if (type == "Int32") return get(std::int32_t{});
    if (type == "UInt32") return get(std::uint32_t{});
    if (type == "Int64") return get(std::int64_t{});
    if (type == "UInt64" && std::is_integral_v<T>) { // wrapped to a negative id: rejected by the caller
      std::uint64_t v = 0;
      std::memcpy(&v, p, 8);
      return v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) ? T(-1)
                                                                                      : static_cast<T>(v);
    }
    return get(std::uint64_t{});
  }

  std::string path_, s_;
  std::size_t base_ = 0, header_ = 4;
  bool compressed_ = false;
  std::uint64_t points_ = 0, cells_ = 0;
  std::vector<VtuArrayRef> arrays_;
};

} // namespace detail

inline VtuFrame read_vtu_appended(const std::string& path) {
  const detail::VtuAppendedFile f(path);
  VtuFrame out;
  out.compressed = f.compressed();
  auto& c = out.mesh;
  auto need = [&](const char* section, const char* name) -> const detail::VtuArrayRef& {
    const auto* a = f.find(section, name);
    if (!a) raise<io_error>(path, ": no DataArray '", name, "' in <", section, ">");
    return *a;
  };
  // points
  const detail::VtuArrayRef* pts = nullptr;
  for (const auto& a : f.arrays())
    if (a.section == "Points") pts = &a;
  if (!pts) raise<io_error>(path, ": no <Points> DataArray");
  if (pts->components != 3) f.fail(*pts, "has ", pts->components, " components (3 expected)");
  const auto p = f.values<double>(*pts, 3 * f.points());
  for (std::size_t i = 0; i < p.size(); i += 3) {
    const Vec3 x(p[i], p[i + 1], p[i + 2]);
    if (!x.allFinite()) f.fail(*pts, "point ", i / 3, " is not finite");
    c.add_vertex(x);
  }
  // material table
  if (const auto* young = f.find("FieldData", "material_young")) {
    const std::uint64_t nm = young->tuples;
    std::vector<Material> mats(static_cast<std::size_t>(nm));
    for (const auto& col : detail::material_columns)
      if (const auto* a = f.find("FieldData", col.name)) {
        const auto v = f.values<double>(*a, nm);
        for (std::size_t m = 0; m < mats.size(); ++m)
          mats[m].*col.member = v[m];
      }
    if (const auto* a = f.find("FieldData", "material_rod_radii")) {
      const auto v = f.values<double>(*a, 2 * nm);
      for (std::size_t m = 0; m < mats.size(); ++m)
        mats[m].rod_radii = Eigen::Vector2d(v[2 * m], v[2 * m + 1]);
    }
    for (auto& m : mats)
      c.add_material(std::move(m));
  }
  // cells
  const auto& types_a = need("Cells", "types");
  const auto& offs_a = need("Cells", "offsets");
  const auto& conn_a = need("Cells", "connectivity");
  const auto types = f.values<std::int64_t>(types_a, f.cells());
  const auto offs = f.values<std::int64_t>(offs_a, f.cells());
  std::int64_t prev = 0;
  for (std::size_t i = 0; i < types.size(); ++i) {
    const std::int64_t t = types[i];
    const int K = t == 3 ? 1 : t == 5 ? 2 : t == 10 ? 3 : -1;
    if (K < 0) f.fail(types_a, "cell ", i, " has unsupported VTK type ", t, " (3, 5, 10 are read)");
    if (offs[i] != prev + K + 1)
      f.fail(offs_a, "cell ", i, " ends at ", offs[i], " after ", prev, " (", K + 1, " points)");
    prev = offs[i];
  }
  const auto conn = f.values<std::int64_t>(conn_a, static_cast<std::uint64_t>(prev));
  std::vector<int> mats;
  if (const auto* m = f.find("CellData", "material")) {
    for (double v : f.values<double>(*m, f.cells())) {
      if (v != std::floor(v) || v < -1 || v >= c.material_count())
        f.fail(*m, "material ", v, " is not -1 or an id of the ", c.material_count(),
               "-entry material table");
      mats.push_back(static_cast<int>(v));
    }
  }
  std::size_t start = 0;
  for (std::size_t i = 0; i < types.size(); ++i) {
    const int K = types[i] == 3 ? 1 : types[i] == 5 ? 2 : 3;
    auto add = [&]<int D>(std::integral_constant<int, D>) {
      Simplex<D> s{};
      for (int a = 0; a <= D; ++a) {
        const std::int64_t v = conn[start + static_cast<std::size_t>(a)];
        if (v < 0 || v >= c.vertex_count())
          f.fail(conn_a, "cell ", i, " references point ", v, " of ", c.vertex_count());
        for (int b = 0; b < a; ++b)
          if (s[static_cast<std::size_t>(b)] == v) f.fail(conn_a, "cell ", i, " repeats point ", v);
        s[static_cast<std::size_t>(a)] = static_cast<int>(v);
      }
      const int id = c.add<D>(s);
      if (!mats.empty() && mats[i] >= 0) c.tag<D>(id, mats[i]);
      out.cells.push_back({D, id});
    };
    with_simplex_dimension(K, add);
    start += static_cast<std::size_t>(K) + 1;
  }
  // fields
  for (const auto& a : f.arrays()) {
    const auto nc = static_cast<std::uint64_t>(a.components);
    if (a.section == "CellData")
      out.cell_fields.push_back({a.name, a.components, f.values<double>(a, nc * f.cells())});
    else if (a.section == "PointData")
      out.point_fields.push_back({a.name, a.components, f.values<double>(a, nc * f.points())});
  }
  return out;
}

} // namespace anydim
