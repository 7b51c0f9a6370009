// SimplicialComplex construction and incidence on a box tet grid of ~100k tets, against a baseline in
// the same run: the usual sort-and-unique extraction of a tet mesh's triangles and edges. The error
// columns are the count mismatch between the two and the Euler characteristic deviation (a ball: 1).
#include <anydim/mesh.hpp>

#include "harness.hpp"

#include <algorithm>
#include <filesystem>

using namespace anydim;

namespace {

struct SortFaces {
  std::size_t triangles = 0, edges = 0;
};

/// Baseline: all tet faces as sorted keys, std::sort + std::unique (no incidence, no orientation).
SortFaces sort_unique(const std::vector<Tet>& tets) {
  std::vector<std::array<int, 3>> tri;
  std::vector<std::array<int, 2>> edg;
  tri.reserve(4 * tets.size());
  edg.reserve(6 * tets.size());
  for (auto t : tets) {
    std::sort(t.begin(), t.end());
    tri.push_back({t[1], t[2], t[3]});
    tri.push_back({t[0], t[2], t[3]});
    tri.push_back({t[0], t[1], t[3]});
    tri.push_back({t[0], t[1], t[2]});
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        edg.push_back({t[a], t[b]});
  }
  std::sort(tri.begin(), tri.end());
  std::sort(edg.begin(), edg.end());
  return {static_cast<std::size_t>(std::unique(tri.begin(), tri.end()) - tri.begin()),
          static_cast<std::size_t>(std::unique(edg.begin(), edg.end()) - edg.begin())};
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_mesh");
  bench::Results res(args);
  const int n = args.quick ? 12 : 26; // 6 n^3 tets: 105456 for n = 26
  const auto grid = make_box_solid(Vec3(0, 0, 0), Vec3(1, 1, 1), {n, n, n}, BoxSplit::six);
  const auto& tets = grid.simplices<3>();
  const std::size_t nt = tets.size();
  std::printf("box grid %d^3 x 6: %zu tets, %d vertices\n", n, nt, grid.vertex_count());

  SortFaces base;
  const double t_base = bench::best_of(args.reps, [&] { base = sort_unique(tets); });

  SimplicialComplex c;
  const double t_build = bench::best_of(args.reps, [&] {
    c = SimplicialComplex();
    for (const auto& x : grid.positions())
      c.add_vertex(x);
    c.reserve<3>(nt);
    c.reserve<2>(2 * nt + 1000);
    c.reserve<1>(nt + 1000);
    for (const auto& t : tets)
      c.add<3>(t);
  });
  const double t_inc = bench::best_of(
      args.reps,
      [&] {
        auto copy = c; // copies carry a stale flag only when modified: force a rebuild
        copy.add_vertex(Vec3(2, 2, 2));
        copy.build_incidence();
      },
      false);
  const double t_copy = bench::best_of(
      args.reps,
      [&] {
        auto copy = c;
        copy.add_vertex(Vec3(2, 2, 2));
      },
      false);
  const double t_incidence = std::max(0.0, t_inc - t_copy);
  std::vector<int> bnd;
  const double t_boundary = bench::best_of(args.reps, [&] { bnd = boundary_faces<3>(c); });
  std::vector<MeshProblem> problems;
  const double t_validate = bench::best_of(
      1, [&] { problems = check_mesh(c); }, false);

  const auto dir = std::filesystem::temp_directory_path() / "anydim_bench_mesh";
  std::filesystem::create_directories(dir);
  const double t_write = bench::best_of(
      1, [&] { write_vtu((dir / "box.vtu").string(), c); }, false);
  VtuMesh back;
  const double t_read = bench::best_of(
      1, [&] { back = read_vtu((dir / "box.vtu").string()); }, false);
  std::filesystem::remove_all(dir);

  const double mismatch = std::abs(static_cast<double>(base.triangles) - c.count<2>()) +
                          std::abs(static_cast<double>(base.edges) - c.count<1>());
  const double euler_dev = std::abs(euler_characteristic(c) - 1);
  const double expected_bnd = 12.0 * n * n;
  const double read_mismatch = std::abs(back.mesh.count<3>() - static_cast<double>(nt)) +
                               std::abs(back.mesh.count<2>() - static_cast<double>(c.count<2>()));

  bench::Table table({"stage", "seconds", "ns/tet", "x sort baseline", "error"});
  auto row = [&](const char* name, double t, double err, const char* key) {
    table.row({name, bench::fmt(t, "%.4f"), bench::fmt(1e9 * t / static_cast<double>(nt), "%.1f"),
               bench::fmt(t / t_base, "%.2f"), bench::fmt(err, "%.3g")});
    res.set(std::string(key) + "_s", t);
    res.set(std::string(key) + "_ratio_vs_sort", t / t_base);
    res.set(std::string(key) + "_error", err);
  };
  row("baseline: sort+unique faces", t_base, 0, "sort_baseline");
  row("add<3> (faces, lookup)", t_build, mismatch, "build");
  row("build_incidence (6 tables)", t_incidence, euler_dev, "incidence");
  row("boundary_faces<3>", t_boundary, std::abs(static_cast<double>(bnd.size()) - expected_bnd), "boundary");
  row("check_mesh (all checks)", t_validate, static_cast<double>(problems.size()), "validate");
  row("write_vtu (ascii)", t_write, 0, "write_vtu");
  row("read_vtu", t_read, read_mismatch, "read_vtu");
  table.print();
  std::printf(
      "errors: face/edge count mismatch vs baseline, |chi - 1|, boundary count - 12 n^2, problems found,"
      " read-back count mismatch\n");
  res.set("tets", static_cast<double>(nt));
  res.set("build_plus_incidence_s", t_build + t_incidence);
  res.write();
  return (mismatch == 0 && euler_dev == 0 && problems.empty()) ? 0 : 1;
}
