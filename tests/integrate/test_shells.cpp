// Shells: cantilever plate under its own weight against Kirchhoff plate theory, membrane patch test.
#include <anydim/elastic.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh/generate.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include <doctest/doctest.h>

#include <cmath>
#include <random>

using namespace anydim;

namespace {
using ShellModel = model_type<ShellParts>;

/// Equilateral triangles of side a in rows of constant x (row spacing a sqrt(3)/2), rows 0..nx
/// (nx even), ny + 1 vertices per row offset by a/2 on odd rows.
ElasticScene equilateral_plate(int nx, int ny, double a) {
  ElasticScene s;
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j)
      s.positions.emplace_back(i * std::sqrt(3.0) / 2.0 * a, (j + 0.5 * (i % 2)) * a, 0.0);
  auto id = [&](int i, int j) { return i * (ny + 1) + j; };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      if (i % 2 == 0) {
        s.triangles.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        if (j + 1 < ny) s.triangles.push_back({id(i, j + 1), id(i + 1, j), id(i + 1, j + 1)});
      } else {
        s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      }
    }
  return s;
}
} // namespace

TEST_CASE("cantilever plate under its own weight converges to the Kirchhoff tip deflection q L^4 / (8 D)") {
  // Reference: with nu = 0 the Kirchhoff solution of a plate clamped along x = 0 and free elsewhere
  // is the cylindrical bend w(x) = q x^2 (6 L^2 - 4 L x + x^2) / (24 D), tip q L^4 / (8 D), for
  // any width. The hinge lattice of an equilateral mesh is a Kirchhoff plate with D (hinge.hpp,
  // c = 1) but lattice Poisson ratio -1/3, which acts only through the free edges y = 0, W: a
  // wide plate (W = 6 L) measured on its centre line removes that (0.15 % left, measured at
  // W = 6 L vs W = 4 L). Y h / D = 1.2e5 (membrane nearly rigid), tip / L ~ 1.2e-3 (linear).
  // The clamp (rows 0 and 1 pinned) acts at the middle of the clamped strip, so L is measured
  // from there to the tip row. Measured: -0.92 % (nx = 6), -0.35 % (8), -0.02 % (12): second
  // order toward a limit within 0.15 % of Kirchhoff. (c = 3, Discrete Shells' weights, would give
  // a third of the deflection.)
  ShellMaterial m;
  m.young = 1e10;
  m.poisson = 0.0;
  m.thickness = 0.01;
  m.density = 100.0;
  const double L = 1.0, W = 6.0, D = flexural_rigidity(m.young, m.poisson, m.thickness);
  const double q = m.density * m.thickness * 9.81, kirchhoff = q * L * L * L * L / (8.0 * D);
  std::vector<double> err;
  for (int nx : {6, 8, 12}) {
    const double a = L / ((nx - 0.5) * std::sqrt(3.0) / 2.0);
    const int ny = static_cast<int>(std::ceil(W / a));
    ElasticScene scene = equilateral_plate(nx, ny, a);
    scene.shell_materials = {m};
    ShellModel model = build_model<ShellParts>(scene);
    IntegratorOptions opt;
    opt.newton_tolerance = 1e-10;
    ImplicitEuler<ShellModel> sim(model, opt);
    for (int j = 0; j <= ny; ++j) {
      sim.pin_vertex(j);
      sim.pin_vertex(ny + 1 + j);
    }
    sim.solve_static();
    const double tip = -sim.position(nx * (ny + 1) + ny / 2).z();
    err.push_back(tip / kirchhoff - 1.0);
    MESSAGE("nx = " << nx << ": centre-line tip " << tip << ", Kirchhoff " << kirchhoff << ", rel. error "
                    << err.back());
  }
  CHECK(std::abs(err[2]) < 0.005);
  CHECK(std::abs(err[1]) < std::abs(err[0]));
  CHECK(std::abs(err[2]) < std::abs(err[1]));
}

TEST_CASE("membrane patch test: a uniform stretch is reproduced exactly") {
  // Irregular mesh (interior vertices jittered), boundary vertices scripted to x = F0 X + b; the
  // static solution of StVK (Gingold) must be the same affine map at every interior vertex, to the
  // Newton tolerance (1e-12 of the size), and the energy must be area * Psi(F0).
  GenerateOptions go;
  SimplicialComplex c = make_rectangle_shell(1.0, 0.8, 6, 5, go);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  ElasticScene scene = scene_from_mesh(c);
  std::vector<char> boundary(scene.positions.size(), 0);
  for (std::size_t v = 0; v < scene.positions.size(); ++v) {
    Vec3& p = scene.positions[v];
    const bool b = p.x() < 1e-9 || p.x() > 1.0 - 1e-9 || p.y() < 1e-9 || p.y() > 0.8 - 1e-9;
    boundary[v] = b;
    if (!b) p += Vec3(u(rng), u(rng), 0.0);
  }
  ShellMaterial m;
  m.young = 1e5;
  m.poisson = 0.3;
  m.thickness = 0.01;
  scene.shell_materials = {m};
  ShellModel model = build_model<ShellParts>(scene);
  IntegratorOptions opt;
  opt.gravity = Vec3::Zero();
  opt.newton_tolerance = 1e-12;
  ImplicitEuler<ShellModel> sim(model, opt);
  Mat3 F0;
  F0 << 1.2, 0.1, 0.0, -0.05, 0.9, 0.0, 0.2, 0.15, 1.0; // stretch, shear and out-of-plane tilt
  const Vec3 b(0.3, -0.1, 0.2);
  for (int v = 0; v < static_cast<int>(scene.positions.size()); ++v)
    if (boundary[static_cast<std::size_t>(v)]) {
      const Vec3 X = scene.positions[static_cast<std::size_t>(v)];
      sim.script_vertex(v, [F0, b, X](double) -> Vec3 { return F0 * X + b; });
    }
  sim.solve_static();
  double err = 0.0;
  for (int v = 0; v < static_cast<int>(scene.positions.size()); ++v)
    err = std::max(err, (sim.position(v) - (F0 * scene.positions[static_cast<std::size_t>(v)] + b)).norm());
  CHECK(err < 1e-10);
  const auto dens = StVK<2>::membrane(m.young, m.poisson, m.thickness);
  const Eigen::Matrix<double, 3, 2> F2 = F0.leftCols<2>(); // the rest plane is z = 0
  CHECK(sim.elastic_energy() == doctest::Approx(0.8 * dens.energy(F2)).epsilon(1e-10));
}
