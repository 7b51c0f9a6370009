#pragma once
// VTK XML UnstructuredGrid (.vtu), ASCII, for ParaView: mixed cells VTK_LINE (3), VTK_TRIANGLE (5),
// VTK_TETRA (10) -- the exported_simplices of every dimension --, per-cell data "dimension", "model"
// (K when tagged, 0 untagged) and "material" (-1 untagged), per-vertex fields (scalars and 3-vectors,
// e.g. velocity), and the material table as FieldData (numbers only; names are not stored).
//
//   void write_vtu(path, const SimplicialComplex&, const std::vector<VertexField>& fields = {},
//                  std::span<const Vec3> positions = {});   // deformed positions, if given
//   VtuMesh read_vtu(path);  // reads what write_vtu writes (ASCII, these cell types only)
#include <anydim/core/dimension.hpp>
#include <anydim/mesh/io/detail/text.hpp>
#include <anydim/mesh/simplicial_complex.hpp>
#include <anydim/mesh/topology.hpp>

#include <fstream>
#include <map>
#include <span>
#include <sstream>
#include <string>
#include <vector>

namespace anydim {

/// A per-vertex field: `components` (1 or 3) values per vertex, vertex-major.
struct VertexField {
  std::string name;
  int components = 1;
  std::vector<double> values;

  static VertexField scalar(std::string n, std::span<const double> v) {
    return {std::move(n), 1, {v.begin(), v.end()}};
  }
  static VertexField vector(std::string n, std::span<const Vec3> v) {
    VertexField f{std::move(n), 3, {}};
    f.values.reserve(3 * v.size());
    for (const auto& x : v)
      f.values.insert(f.values.end(), {x[0], x[1], x[2]});
    return f;
  }
};

struct VtuMesh {
  SimplicialComplex mesh;
  std::vector<VertexField> fields;
  [[nodiscard]] const VertexField& field(const std::string& name) const {
    for (const auto& f : fields)
      if (f.name == name) return f;
    raise<io_error>("read_vtu: no point field named '", name, "'");
  }
};

namespace detail {
inline constexpr int vtk_cell_type(int K) {
  return K == 1 ? 3 : K == 2 ? 5 : 10;
}

/// Material table columns written as FieldData.
struct MaterialColumn {
  const char* name;
  double Material::*member;
};
inline constexpr MaterialColumn material_columns[] = {
    {"material_young", &Material::young},
    {"material_poisson", &Material::poisson},
    {"material_density", &Material::density},
    {"material_thickness", &Material::thickness},
    {"material_damping_mass", &Material::damping_mass},
    {"material_damping_stiffness", &Material::damping_stiffness},
};
} // namespace detail

inline void write_vtu(const std::string& path, const SimplicialComplex& c,
                      const std::vector<VertexField>& fields = {}, std::span<const Vec3> positions = {}) {
  std::vector<Vec3> storage;
  const auto& x = detail::checked_positions(c, positions, storage, path);
  for (const auto& f : fields) {
    if (f.components != 1 && f.components != 3)
      raise<io_error>(path, ": vertex field '", f.name, "' has ", f.components,
                      " components (1 or 3 supported)");
    if (f.values.size() != static_cast<std::size_t>(f.components) * x.size())
      raise<io_error>(path, ": vertex field '", f.name, "' has ", f.values.size(), " values for ", x.size(),
                      " vertices x ", f.components, " components");
    for (double v : f.values)
      if (!std::isfinite(v)) raise<io_error>(path, ": vertex field '", f.name, "' has a non-finite value");
  }
  const auto e1 = exported_simplices<1>(c), e2 = exported_simplices<2>(c), e3 = exported_simplices<3>(c);
  const std::size_t ncells = e1.size() + e2.size() + e3.size();
  detail::TextWriter w(path);
  auto& o = w.stream();
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
       "byte_order=\"LittleEndian\">\n"
    << "<UnstructuredGrid>\n";
  if (c.material_count() > 0) {
    o << "<FieldData>\n";
    for (const auto& col : detail::material_columns) {
      o << "<DataArray type=\"Float64\" Name=\"" << col.name << "\" NumberOfTuples=\"" << c.material_count()
        << "\" format=\"ascii\">\n";
      for (const auto& m : c.material_table())
        o << m.*col.member << ' ';
      o << "\n</DataArray>\n";
    }
    o << "<DataArray type=\"Float64\" Name=\"material_rod_radii\" NumberOfComponents=\"2\" NumberOfTuples=\""
      << c.material_count() << "\" format=\"ascii\">\n";
    for (const auto& m : c.material_table())
      o << m.rod_radii[0] << ' ' << m.rod_radii[1] << ' ';
    o << "\n</DataArray>\n</FieldData>\n";
  }
  o << "<Piece NumberOfPoints=\"" << x.size() << "\" NumberOfCells=\"" << ncells << "\">\n";
  o << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& p : x)
    o << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  o << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
       "format=\"ascii\">\n";
  auto each = [&](auto&& f) {
    for (int id : e1)
      f(std::integral_constant<int, 1>{}, id);
    for (int id : e2)
      f(std::integral_constant<int, 2>{}, id);
    for (int id : e3)
      f(std::integral_constant<int, 3>{}, id);
  };
  each([&]<int K>(std::integral_constant<int, K>, int id) {
    for (int v : c.simplex<K>(id))
      o << v << ' ';
    o << '\n';
  });
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  long long off = 0;
  each([&]<int K>(std::integral_constant<int, K>, int) { o << (off += K + 1) << ' '; });
  o << "\n</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  each([&]<int K>(std::integral_constant<int, K>, int) { o << detail::vtk_cell_type(K) << ' '; });
  o << "\n</DataArray>\n</Cells>\n<CellData Scalars=\"material\">\n";
  o << "<DataArray type=\"Int32\" Name=\"dimension\" format=\"ascii\">\n";
  each([&]<int K>(std::integral_constant<int, K>, int) { o << K << ' '; });
  o << "\n</DataArray>\n<DataArray type=\"Int32\" Name=\"model\" format=\"ascii\">\n";
  each([&]<int K>(std::integral_constant<int, K>, int id) { o << (c.is_tagged<K>(id) ? K : 0) << ' '; });
  o << "\n</DataArray>\n<DataArray type=\"Int32\" Name=\"material\" format=\"ascii\">\n";
  each([&]<int K>(std::integral_constant<int, K>, int id) { o << c.material<K>(id) << ' '; });
  o << "\n</DataArray>\n</CellData>\n";
  if (!fields.empty()) {
    o << "<PointData>\n";
    for (const auto& f : fields) {
      o << "<DataArray type=\"Float64\" Name=\"" << f.name << "\" NumberOfComponents=\"" << f.components
        << "\" format=\"ascii\">\n";
      for (std::size_t i = 0; i < f.values.size(); ++i)
        o << f.values[i] << ((i + 1) % static_cast<std::size_t>(f.components) ? ' ' : '\n');
      o << "</DataArray>\n";
    }
    o << "</PointData>\n";
  }
  o << "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  w.close();
}

namespace detail {
struct XmlArray {
  std::map<std::string, std::string> attr;
  std::string text;
  int line = 0;
  std::string section; // enclosing Points / Cells / CellData / PointData / FieldData
};

/// The DataArray elements of an ASCII VTK XML file (a small scanner for what write_vtu writes).
inline std::vector<XmlArray> scan_data_arrays(const std::string& path) {
  std::ifstream in(path);
  if (!in) raise<io_error>(path, ": cannot open file for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  if (s.find("<VTKFile") == std::string::npos || s.find("UnstructuredGrid") == std::string::npos)
    raise<io_error>(path, ":1: not a VTK UnstructuredGrid XML file");
  std::vector<XmlArray> out;
  auto line_at = [&](std::size_t pos) {
    return 1 + static_cast<int>(std::count(s.begin(), s.begin() + static_cast<long>(pos), '\n'));
  };
  std::string section;
  std::size_t pos = 0;
  while (true) {
    const std::size_t lt = s.find('<', pos);
    if (lt == std::string::npos) break;
    const std::size_t gt = s.find('>', lt);
    if (gt == std::string::npos) raise<io_error>(path, ":", line_at(lt), ": unterminated tag");
    const std::string tag = s.substr(lt + 1, gt - lt - 1);
    pos = gt + 1;
    for (const char* sec : {"Points", "Cells", "CellData", "PointData", "FieldData"})
      if (tag == sec || tag.starts_with(std::string(sec) + " ")) section = sec;
    if (!tag.starts_with("DataArray")) continue;
    XmlArray a;
    a.line = line_at(lt);
    a.section = section;
    std::size_t i = 9;
    while (true) { // attributes name="value"
      const std::size_t eq = tag.find('=', i);
      if (eq == std::string::npos) break;
      std::size_t k = eq;
      while (k > 0 && tag[k - 1] == ' ')
        --k;
      std::size_t b = tag.rfind(' ', k - 1);
      const std::string key = tag.substr(b + 1, k - b - 1);
      const std::size_t q1 = tag.find('"', eq), q2 = tag.find('"', q1 + 1);
      if (q1 == std::string::npos || q2 == std::string::npos)
        raise<io_error>(path, ":", a.line, ": malformed attribute");
      a.attr[key] = tag.substr(q1 + 1, q2 - q1 - 1);
      i = q2 + 1;
    }
    if (a.attr.count("format") && a.attr["format"] != "ascii")
      raise<io_error>(path, ":", a.line, ": DataArray '", a.attr["Name"],
                      "' is not ASCII (format=", a.attr["format"], ")");
    const std::size_t end = s.find("</DataArray>", pos);
    if (end == std::string::npos) raise<io_error>(path, ":", a.line, ": DataArray without </DataArray>");
    a.text = s.substr(pos, end - pos);
    pos = end + 12;
    out.push_back(std::move(a));
  }
  return out;
}

inline std::vector<double> numbers(const XmlArray& a, const std::string& path) {
  std::istringstream in(a.text);
  std::vector<double> v;
  std::string t;
  while (in >> t) {
    char* e = nullptr;
    const double d = std::strtod(t.c_str(), &e);
    if (e != t.c_str() + t.size()) raise<io_error>(path, ":", a.line, ": bad number '", t, "' in DataArray");
    v.push_back(d);
  }
  return v;
}
} // namespace detail

inline VtuMesh read_vtu(const std::string& path) {
  const auto arrays = detail::scan_data_arrays(path);
  VtuMesh out;
  auto& c = out.mesh;
  const detail::XmlArray *points = nullptr, *conn = nullptr, *offs = nullptr, *types = nullptr,
                         *mat = nullptr;
  std::map<std::string, std::vector<double>> fielddata;
  for (const auto& a : arrays) {
    const auto it = a.attr.find("Name");
    const std::string name = it == a.attr.end() ? "" : it->second;
    if (a.section == "Points")
      points = &a;
    else if (a.section == "Cells" && name == "connectivity")
      conn = &a;
    else if (a.section == "Cells" && name == "offsets")
      offs = &a;
    else if (a.section == "Cells" && name == "types")
      types = &a;
    else if (a.section == "CellData" && name == "material")
      mat = &a;
    else if (a.section == "FieldData")
      fielddata[name] = detail::numbers(a, path);
    else if (a.section == "PointData") {
      const auto nc = a.attr.count("NumberOfComponents") ? std::stoi(a.attr.at("NumberOfComponents")) : 1;
      out.fields.push_back({name, nc, detail::numbers(a, path)});
    }
  }
  if (!points || !conn || !offs || !types) raise<io_error>(path, ": missing Points or Cells arrays");
  const auto p = detail::numbers(*points, path);
  if (p.size() % 3) raise<io_error>(path, ":", points->line, ": point coordinates are not a multiple of 3");
  for (std::size_t i = 0; i < p.size(); i += 3) {
    const Vec3 x(p[i], p[i + 1], p[i + 2]);
    if (!x.allFinite()) raise<io_error>(path, ":", points->line, ": point ", i / 3, " is not finite");
    c.add_vertex(x);
  }
  for (const auto& f : out.fields)
    if (f.values.size() != static_cast<std::size_t>(f.components * c.vertex_count()))
      raise<io_error>(path, ": point field '", f.name, "' has ", f.values.size(), " values for ",
                      c.vertex_count(), " points");
  if (fielddata.count("material_young")) {
    const std::size_t nm = fielddata["material_young"].size();
    for (std::size_t m = 0; m < nm; ++m) {
      Material mm;
      for (const auto& col : detail::material_columns)
        if (fielddata.count(col.name) && fielddata[col.name].size() == nm)
          mm.*col.member = fielddata[col.name][m];
      if (fielddata.count("material_rod_radii") && fielddata["material_rod_radii"].size() == 2 * nm)
        mm.rod_radii = Eigen::Vector2d(fielddata["material_rod_radii"][2 * m],
                                       fielddata["material_rod_radii"][2 * m + 1]);
      c.add_material(mm);
    }
  }
  const auto cv = detail::numbers(*conn, path), ov = detail::numbers(*offs, path),
             tv = detail::numbers(*types, path);
  const auto mv = mat ? detail::numbers(*mat, path) : std::vector<double>{};
  if (ov.size() != tv.size() || (mat && mv.size() != tv.size()))
    raise<io_error>(path, ":", types->line, ": ", tv.size(), " cell types, ", ov.size(), " offsets, ",
                    mv.size(), " materials");
  std::size_t start = 0;
  for (std::size_t i = 0; i < tv.size(); ++i) {
    const auto end = static_cast<std::size_t>(ov[i]);
    const int type = static_cast<int>(tv[i]);
    const int K = type == 3 ? 1 : type == 5 ? 2 : type == 10 ? 3 : -1;
    if (K < 0) raise<io_error>(path, ":", types->line, ": cell ", i, " has unsupported VTK type ", type);
    if (end != start + static_cast<std::size_t>(K) + 1 || end > cv.size())
      raise<io_error>(path, ":", offs->line, ": cell ", i, " has inconsistent offsets");
    auto add = [&]<int D>(std::integral_constant<int, D>) {
      Simplex<D> s{};
      for (int a = 0; a <= D; ++a) {
        const double v = cv[start + static_cast<std::size_t>(a)];
        if (v < 0 || v >= c.vertex_count())
          raise<io_error>(path, ":", conn->line, ": cell ", i, " references point ", v);
        s[static_cast<std::size_t>(a)] = static_cast<int>(v);
      }
      const int id = c.add<D>(s);
      if (mat && mv[i] >= 0) c.tag<D>(id, static_cast<int>(mv[i]));
    };
    with_simplex_dimension(K, add);
    start = end;
  }
  return out;
}

} // namespace anydim
