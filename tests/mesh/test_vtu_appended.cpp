// Binary appended VTU frames (zlib-compressed and raw) and the PVD collection writer. Every double is
// compared for exact (bitwise) equality: the arrays are stored as raw IEEE-754 bytes, so nothing is
// rounded on the way out or back.
#include <anydim/mesh.hpp>
#include <anydim/mesh/io/pvd.hpp>
#include <anydim/mesh/io/vtu_appended.hpp>

#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

using namespace anydim;

namespace vtu_appended_test { // named: the mesh tests are one unity TU

#if defined(ANYDIM_HAS_ZLIB)
constexpr bool have_zlib = true;
#else
constexpr bool have_zlib = false; // compressed cases check the "needs zlib" error instead
#endif

std::filesystem::path scratch() {
  auto d = std::filesystem::temp_directory_path() / ("anydim_vtu_appended_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void spit(const std::filesystem::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!same_bits(a[i], b[i])) return false;
  return true;
}

Material mat(double young, double thickness) {
  Material m;
  m.young = young;
  m.thickness = thickness;
  m.rod_radii = {2e-3 / 3, 1e-3 / 7};
  m.damping_mass = 0.1 / 3;
  return m;
}

/// A tet box, a shell flap welded to its top edge x = 1 and a rod standing on the corner (1, 1, 1):
/// three models, three materials, shared vertices.
SimplicialComplex mixed() {
  auto c = make_box_solid(Vec3(0, 0, 0), Vec3(1, 1, 1), {2, 2, 2}, BoxSplit::six, {mat(1e5, 1e-3), true});
  auto shell = make_rectangle_shell(1, 1, 2, 2, {mat(1e6 / 3, 2e-3), true});
  transform_vertices(shell, [](const Vec3& x) { return Vec3(x + Vec3(1, 0, 1)); });
  merge_into(c, shell, 1e-9);
  auto rod = make_polyline_rod({Vec3(1, 1, 1), Vec3(1, 1, 1.5), Vec3(1.1, 1, 2), Vec3(1.3, 1.1, 2.2)}, false,
                               {mat(1e8, 1e-3), true});
  merge_into(c, rod, 1e-9);
  return c;
}

/// Positions off the rest shape (not short decimals), a smooth scalar, a vector, and two cell fields.
struct Frame {
  std::vector<Vec3> x;
  std::vector<VertexField> point_fields;
  std::vector<VtuCellField> cell_fields;
};
Frame frame_of(const SimplicialComplex& c) {
  Frame f;
  std::vector<double> temperature;
  std::vector<Vec3> velocity;
  for (int v = 0; v < c.vertex_count(); ++v) {
    const Vec3& p = c.position(v);
    f.x.push_back(p + 1e-3 * Vec3(std::sin(v), std::cos(3.0 * v), 1.0 / (v + 3)));
    temperature.push_back(std::exp(-p.squaredNorm() / 3));
    velocity.push_back(p.cross(Vec3(0.1, 0.2, std::numbers::pi)));
  }
  temperature[0] = std::numeric_limits<double>::denorm_min(); // a subnormal and a signed zero survive too
  temperature[1] = -0.0;
  f.point_fields = {VertexField::scalar("temperature", temperature),
                    VertexField::vector("velocity", velocity)};
  const auto cells = vtu_cells(c);
  std::vector<double> component, strain;
  for (const auto& [K, id] : cells) {
    component.push_back(K == 3 ? 0 : K == 2 ? 1 : 2); // e.g. a connected-component id per model
    strain.insert(strain.end(), {std::sqrt(2.0 + id), 1.0 / (7 + K), -std::log(3.0 + id)});
  }
  f.cell_fields = {VtuCellField::scalar("component", component), VtuCellField{"strain", 3, strain}};
  return f;
}

/// The 3 header integers of the named array's compressed block layout, read straight from the bytes.
std::array<std::uint64_t, 3> block_header(const std::string& file, const std::string& name) {
  const auto at = file.find("Name=\"" + name + "\"");
  REQUIRE(at != std::string::npos);
  const auto o = file.find("offset=\"", at) + 8;
  const std::uint64_t offset = std::stoull(file.substr(o, file.find('"', o) - o));
  const auto base = file.find('_', file.find("<AppendedData")) + 1;
  std::array<std::uint64_t, 3> h{};
  std::memcpy(h.data(), file.data() + base + offset, 24);
  return h;
}

/// Reads `p`; returns 0 on success, 1 on io_error, 2 on any other exception (never acceptable).
int outcome(const std::filesystem::path& p) {
  try {
    (void)read_vtu_appended(p.string());
    return 0;
  } catch (const io_error&) {
    return 1;
  } catch (...) {
    return 2;
  }
}

} // namespace vtu_appended_test

using namespace vtu_appended_test;

TEST_CASE("appended VTU: mixed rod / shell / solid round trip, compressed and raw, bit for bit") {
  const auto c = mixed();
  REQUIRE(c.tagged<1>().size() == 3);
  REQUIRE(c.tagged<2>().size() == 8);
  REQUIRE(c.count<3>() == 48);
  const auto fr = frame_of(c);
  const auto cells = vtu_cells(c);
  CHECK(cells.size() == 3 + 8 + 48);             // no untagged triangle or edge is maximal here
  for (std::size_t i = 1; i < cells.size(); ++i) // the documented order: by dimension, then by id
    CHECK((cells[i - 1].dimension < cells[i].dimension ||
           (cells[i - 1].dimension == cells[i].dimension && cells[i - 1].id < cells[i].id)));
  const auto dir = scratch();
  for (const bool compress : {true, false}) {
    CAPTURE(compress);
    const auto path = (dir / (compress ? "z.vtu" : "raw.vtu")).string();
    if (compress && !have_zlib) {
      CHECK_THROWS_WITH_AS(write_vtu_appended(path, c, {}, {}), doctest::Contains("needs zlib"), io_error);
      continue;
    }
    write_vtu_appended(path, c, fr.point_fields, fr.cell_fields, fr.x, {.compress = compress});
    const std::string text = slurp(path);
    CHECK((text.find("compressor=\"vtkZLibDataCompressor\"") != std::string::npos) == compress);
    CHECK(text.find("header_type=\"UInt64\"") != std::string::npos);
    CHECK(text.find("<AppendedData encoding=\"raw\">") != std::string::npos);

    const auto r = read_vtu_appended(path);
    CHECK(r.compressed == compress);
    REQUIRE(r.mesh.vertex_count() == c.vertex_count());
    for (int v = 0; v < c.vertex_count(); ++v)
      for (int a = 0; a < 3; ++a)
        CHECK(same_bits(r.mesh.position(v)[a], fr.x[static_cast<std::size_t>(v)][a]));
    // every cell in the written order, with its stored vertex order and its material
    REQUIRE(r.cells.size() == cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const auto [K, id] = cells[i];
      REQUIRE(r.cells[i].dimension == K);
      const int rid = r.cells[i].id;
      if (K == 1) {
        CHECK(r.mesh.simplex<1>(rid) == c.simplex<1>(id));
        CHECK(r.mesh.material<1>(rid) == c.material<1>(id));
      } else if (K == 2) {
        CHECK(r.mesh.simplex<2>(rid) == c.simplex<2>(id));
        CHECK(r.mesh.material<2>(rid) == c.material<2>(id));
      } else {
        CHECK(r.mesh.simplex<3>(rid) == c.simplex<3>(id));
        CHECK(r.mesh.material<3>(rid) == c.material<3>(id));
      }
    }
    REQUIRE(r.mesh.material_count() == c.material_count());
    for (int m = 0; m < c.material_count(); ++m) {
      CHECK(same_bits(r.mesh.material_at(m).young, c.material_at(m).young));
      CHECK(same_bits(r.mesh.material_at(m).thickness, c.material_at(m).thickness));
      CHECK(same_bits(r.mesh.material_at(m).damping_mass, c.material_at(m).damping_mass));
      CHECK(same_bits(r.mesh.material_at(m).rod_radii[1], c.material_at(m).rod_radii[1]));
    }
    for (const auto& f : fr.point_fields) {
      CHECK(r.point_field(f.name).components == f.components);
      CHECK(same_bits(r.point_field(f.name).values, f.values));
    }
    for (const auto& f : fr.cell_fields) {
      CHECK(r.cell_field(f.name).components == f.components);
      CHECK(same_bits(r.cell_field(f.name).values, f.values));
    }
    // the default cell data of write_vtu
    const auto& dim = r.cell_field("dimension").values;
    const auto& model = r.cell_field("model").values;
    const auto& material = r.cell_field("material").values;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      CHECK(dim[i] == cells[i].dimension);
      CHECK(model[i] == cells[i].dimension); // every exported cell is tagged in this mesh
      CHECK(material[i] == (cells[i].dimension == 3 ? 0 : cells[i].dimension == 2 ? 1 : 2));
    }
  }
  // no positions given: the rest positions; no fields at all
  write_vtu_appended((dir / "rest.vtu").string(), c, {}, {}, {}, {.compress = have_zlib});
  const auto r = read_vtu_appended((dir / "rest.vtu").string());
  CHECK(r.mesh.positions() == c.positions());
  CHECK(r.point_fields.empty());
  CHECK(r.cell_fields.size() == 3);
  std::filesystem::remove_all(dir);
}

#if defined(ANYDIM_HAS_ZLIB)
TEST_CASE("appended VTU: multi-block zlib arrays, full last blocks, compression pays on smooth fields") {
  const auto c =
      make_box_solid(Vec3(0, 0, 0), Vec3(1, 1, 1), {16, 16, 16}, BoxSplit::six, {Material{}, true});
  REQUIRE(c.vertex_count() == 17 * 17 * 17);
  std::vector<Vec3> u;
  for (const auto& p : c.positions())
    u.push_back(Vec3(std::sin(p.x()), std::cos(p.y()), p.z() * p.z()));
  const std::vector<VertexField> fields{VertexField::vector("displacement", u)};
  const auto dir = scratch();
  const auto z = (dir / "z.vtu").string(), raw = (dir / "raw.vtu").string();
  write_vtu_appended(z, c, fields, {});
  write_vtu_appended(raw, c, fields, {}, {}, {.compress = false});

  const std::uint64_t bytes = 3 * 8 * u.size(); // 117912
  const auto h = block_header(slurp(z), "displacement");
  CHECK(h[0] == (bytes + 32767) / 32768); // 4 blocks
  CHECK(h[0] > 1);
  CHECK(h[1] == 32768);
  CHECK(h[2] == bytes % 32768);
  const auto rz = read_vtu_appended(z);
  CHECK(same_bits(rz.point_field("displacement").values, fields[0].values));
  CHECK(rz.mesh.simplices<3>() == c.simplices<3>());

  const auto zs = std::filesystem::file_size(z), rs = std::filesystem::file_size(raw);
  MESSAGE("compressed ", zs, " bytes, raw ", rs, " bytes");
  CHECK(zs < rs);
  CHECK(same_bits(read_vtu_appended(raw).point_field("displacement").values, fields[0].values));

  // a block size dividing the array: the last block is full, written as 0 (VTK's convention)
  const auto full = (dir / "full.vtu").string();
  write_vtu_appended(full, c, fields, {}, {}, {.level = 9, .block_size = 408});
  const auto hf = block_header(slurp(full), "displacement");
  CHECK(hf[0] == bytes / 408); // 289
  CHECK(hf[1] == 408);
  CHECK(hf[2] == 0);
  CHECK(same_bits(read_vtu_appended(full).point_field("displacement").values, fields[0].values));
  std::filesystem::remove_all(dir);
}

#endif

TEST_CASE("appended VTU: truncated and corrupted files raise io_error naming the file") {
  const auto c = mixed();
  const auto fr = frame_of(c);
  const auto dir = scratch();
  for (const bool compress : {true, false}) {
    CAPTURE(compress);
    if (compress && !have_zlib) continue;
    const auto good = dir / "good.vtu", bad = dir / "bad.vtu";
    write_vtu_appended(good.string(), c, fr.point_fields, fr.cell_fields, fr.x, {.compress = compress});
    const std::string s = slurp(good);
    const std::string bad_s = bad.string();

    // every cut (stride 3, and each of the last 64 lengths) is an io_error, never a crash or a success;
    // only the final '\n' may go (the file still ends with </VTKFile>)
    int tried = 0, not_io = 0;
    for (std::size_t n = 0; n + 1 < s.size(); n += (n + 64 >= s.size() ? 1 : 3)) {
      spit(bad, s.substr(0, n));
      not_io += outcome(bad) != 1;
      ++tried;
    }
    MESSAGE(tried, " truncations of ", s.size(), " bytes");
    CHECK(not_io == 0);
    spit(bad, s.substr(0, s.size() / 2));
    CHECK_THROWS_WITH_AS(read_vtu_appended(bad_s), doctest::Contains(bad_s.c_str()), io_error);

    // a corrupted block header: the Points array's first header integer
    const auto base = s.find('_', s.find("<AppendedData")) + 1;
    const auto at = s.find("offset=\"", s.find("Name=\"Points\"")) + 8;
    const std::size_t p = base + std::stoull(s.substr(at, s.find('"', at) - at));
    std::string t = s;
    const std::uint64_t huge = std::uint64_t{1} << 60;
    std::memcpy(t.data() + p, &huge, 8);
    spit(bad, t);
    CHECK_THROWS_WITH_AS(read_vtu_appended(bad_s), doctest::Contains("bad header"), io_error);
    if (compress) {
      t = s; // block size 0
      std::memset(t.data() + p + 8, 0, 8);
      spit(bad, t);
      CHECK_THROWS_WITH_AS(read_vtu_appended(bad_s), doctest::Contains("bad header"), io_error);
      t = s; // garbage inside the first compressed block of Points
      std::uint64_t nb = 0;
      std::memcpy(&nb, s.data() + p, 8);
      for (std::size_t k = 0; k < 8; ++k)
        t[p + 24 + 8 * nb + 2 + k] = static_cast<char>(0xA5 ^ k);
      spit(bad, t);
      CHECK_THROWS_WITH_AS(read_vtu_appended(bad_s), doctest::Contains("zlib failure"), io_error);
    }

    // random single-byte flips in the binary part: read or io_error, nothing else
    std::mt19937 rng(7);
    std::uniform_int_distribution<std::size_t> pos(base, s.size() - 1);
    int flips_not_io = 0;
    for (int k = 0; k < 300; ++k) {
      t = s;
      t[pos(rng)] ^= static_cast<char>(1 + rng() % 255);
      spit(bad, t);
      flips_not_io += outcome(bad) == 2;
    }
    CHECK(flips_not_io == 0);
  }
  CHECK_THROWS_WITH_AS(read_vtu_appended((dir / "missing.vtu").string()), doctest::Contains("missing.vtu"),
                       io_error);
  // an ASCII file of write_vtu is not appended
  write_vtu((dir / "ascii.vtu").string(), c);
  CHECK_THROWS_WITH_AS(read_vtu_appended((dir / "ascii.vtu").string()), doctest::Contains("AppendedData"),
                       io_error);
  std::filesystem::remove_all(dir);
}

TEST_CASE("appended VTU: the writer rejects bad fields and encodings") {
  const auto c = mixed();
  const auto fr = frame_of(c);
  const auto path = (scratch() / "w.vtu").string();
  auto cf = fr.cell_fields;
  cf[0].values.pop_back();
  CHECK_THROWS_WITH_AS(write_vtu_appended(path, c, {}, cf), doctest::Contains("values for"), io_error);
  cf = fr.cell_fields;
  cf[0].name = "material";
  CHECK_THROWS_WITH_AS(write_vtu_appended(path, c, {}, cf), doctest::Contains("used twice"), io_error);
  auto pf = fr.point_fields;
  pf[0].values[3] = std::nan("");
  CHECK_THROWS_WITH_AS(write_vtu_appended(path, c, pf, {}), doctest::Contains("non-finite"), io_error);
  pf = fr.point_fields;
  pf[1].name = "a\"b";
  CHECK_THROWS_AS(write_vtu_appended(path, c, pf, {}), io_error);
  CHECK_THROWS_WITH_AS(write_vtu_appended(path, c, {}, {}, {}, {.level = 12}), doctest::Contains("level"),
                       io_error);
  CHECK_THROWS_WITH_AS(write_vtu_appended(path, c, {}, {}, {}, {.block_size = 0}),
                       doctest::Contains("block_size"), io_error);
  std::filesystem::remove_all(scratch());
}

TEST_CASE("PvdWriter: the collection is complete after every add, written through a temporary") {
  const auto c = mixed();
  const auto dir = scratch() / "run";
  PvdWriter pvd(dir, "run");
  CHECK(std::filesystem::exists(dir / "run.pvd")); // an empty, valid collection from the start
  CHECK(slurp(dir / "run.pvd").find("<Collection>\n</Collection>") != std::string::npos);
  const std::vector<double> times{0.0, 1.0 / 3, 2.5e-3};
  for (std::size_t k = 0; k < times.size(); ++k) {
    const std::string rel = "frames/run_" + std::to_string(k) + ".vtu";
    std::filesystem::create_directories(dir / "frames");
    std::vector<Vec3> x = c.positions();
    for (auto& p : x)
      p.z() += times[k];
    write_vtu_appended((dir / rel).string(), c, {}, {}, x, {.compress = have_zlib});
    pvd.add(times[k], rel);
  }
  CHECK(pvd.size() == 3);
  CHECK(pvd.path() == dir / "run.pvd");
  CHECK_FALSE(std::filesystem::exists(dir / "run.pvd.tmp"));

  // a tiny XML scan: the envelope, then each DataSet's timestep and file
  const std::string s = slurp(dir / "run.pvd");
  CHECK(s.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\""));
  CHECK(s.ends_with("</Collection>\n</VTKFile>\n"));
  auto attr = [](const std::string& tag, const std::string& key) {
    const auto a = tag.find(key + "=\"") + key.size() + 2;
    return tag.substr(a, tag.find('"', a) - a);
  };
  std::size_t n = 0;
  for (std::size_t at = s.find("<DataSet"); at != std::string::npos; at = s.find("<DataSet", at + 1), ++n) {
    const std::string tag = s.substr(at, s.find("/>", at) - at);
    REQUIRE(n < times.size());
    CHECK(std::stod(attr(tag, "timestep")) == times[n]); // shortest round-trip decimal: exact
    CHECK(attr(tag, "file") == "frames/run_" + std::to_string(n) + ".vtu");
    const auto frame = read_vtu_appended((dir / attr(tag, "file")).string());
    CHECK(frame.mesh.position(0).z() == c.position(0).z() + times[n]);
  }
  CHECK(n == 3);
  CHECK_THROWS_AS(pvd.add(std::nan(""), "x.vtu"), io_error);
  CHECK_THROWS_AS(pvd.add(1.0, "/abs/x.vtu"), io_error);
  CHECK(pvd.size() == 3);
  std::filesystem::remove_all(scratch());
}
