// The smoke solver of Algorithm 1 end to end (2D and 3D from one code path): rest under gravity,
// a uniform wind tunnel, a buoyant plume around a solid, the stage report, and bad input.
#include "support.hpp"

#include <anydim/fluid.hpp>
#include <anydim/fluid/curlflow_interpolation.hpp>

#include <doctest/doctest.h>

using namespace anydim;
using anydim::test::Dim;

namespace {
template <int D>
SmokeConfig<D> plume_config(int n) {
  IVec<D> c{};
  c.fill(n);
  c[D - 1] = 2 * n;
  SmokeConfig<D> cfg{Lattice<D>(c, 1.0 / n)};
  cfg.walls.set(D - 1, 1, WallType::open); // smoke leaves through the top
  cfg.buoyancy.alpha = 0.1;
  cfg.buoyancy.beta = 2.0;
  Vec<D> lo = Vec<D>::Constant(0.35), hi = Vec<D>::Constant(0.65);
  lo[D - 1] = 0.05, hi[D - 1] = 0.25;
  cfg.sources.push_back({lo, hi, 1.0, 1.0, {}});
  cfg.emitters.emplace_back(lo, hi, 2000.0, 3);
  return cfg;
}
template <int D>
Sphere<D> obstacle() {
  Vec<D> c = Vec<D>::Constant(0.5);
  c[D - 1] = 0.8;
  return Sphere<D>(c, 0.18);
}
} // namespace

TEST_CASE_TEMPLATE("smoke solver: a fluid at rest under gravity around a solid stays at rest", T, Dim<2>,
                   Dim<3>) {
  constexpr int D = T::value;
  SmokeConfig<D> cfg{anydim::test::box_lattice<D>(D == 2 ? 24 : 12)};
  cfg.gravity[D - 1] = -9.81;
  cfg.buoyancy.beta = 0.0;
  SmokeSolver<D> s(cfg, Sphere<D>(Vec<D>::Constant(0.5), 0.2));
  for (int k = 0; k < 4; ++k)
    s.step(0.05);
  // pressure balances gravity exactly in the discrete sense (q linear), to the solve tolerance
  CHECK(s.velocity().max_abs() < 1e-7 * 9.81 * 0.05);
  CHECK(s.timer().at("particle advection").skipped == 4);
  CHECK(s.timer().at("forces").calls == 4);
  CHECK(s.timer().at("sources").skipped == 4);
}

TEST_CASE_TEMPLATE("smoke solver: a uniform inflow through an empty wind tunnel stays uniform", T, Dim<2>,
                   Dim<3>) {
  constexpr int D = T::value;
  for (WallType outlet : {WallType::open, WallType::inflow}) {
    SmokeConfig<D> cfg{anydim::test::box_lattice<D>(D == 2 ? 24 : 10)};
    const double U = 0.8;
    cfg.walls = ExteriorBoundary<D>::channel(0, outlet);
    cfg.wall_velocity[0] = {U, U};
    cfg.velocity_advection = AdvectionScheme::maccormack;
    SmokeSolver<D> s(cfg);
    normal_component(s.velocity(), 0).fill(U);
    for (int k = 0; k < 5; ++k)
      s.step(0.05);
    double dev = 0.0;
    normal_component(s.velocity(), 0).for_each([&](const IVec<D>& i) {
      dev = std::max(dev, std::abs(normal_component(s.velocity(), 0)(i) - U));
    });
    for (int a = 1; a < D; ++a)
      dev = std::max(dev, normal_component(s.velocity(), a).max_abs());
    CHECK(dev < 1e-10); // advection of a constant is exact; the projection sees zero divergence
  }
}

TEST_CASE_TEMPLATE(
    "smoke plume around a sphere: divergence-free after every projection, rising smoke, stage report", T,
    Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  auto cfg = plume_config<D>(D == 2 ? 24 : 10);
  cfg.scalar_advection = AdvectionScheme::maccormack;
  SmokeSolver<D> s(cfg, obstacle<D>());
  REQUIRE(s.geometry().cut_cells() > 0);
  double height0 = 0.0;
  long psi_builds = 0;
  // A builder that times a (trivial) "psi construction" and checks what Curl-Flow would consume:
  // the fluxes W u are divergence free in the uniform sense (eq. 10.1).
  auto builder = [&](const InterpolantContext<D>& c) {
    auto sc = c.timer.scope("psi construction");
    ++psi_builds;
    const auto fl = c.face_fluxes();
    CHECK(max_divergence(fl).max_abs <= s.last_projection().divergence_bound * (1 + 1e-9) + 1e-14);
    return MacMultilinear<D>(c.velocity);
  };
  for (int k = 0; k < 6; ++k) {
    const auto rep = k < 3 ? s.step(0.04) : s.step(0.04, builder);
    CHECK(rep.projection.solve.converged);
    // the raw cut-cell divergence of eq. 9.9 / 9.10 is bounded by the solve tolerance; check the
    // state right after the projection (the builder saw it) through the report
    CHECK(rep.projection.max_divergence <= rep.projection.divergence_bound * (1 + 1e-9));
    if (k == 0) {
      double m = 0, my = 0;
      s.density()[0].for_each([&](const IVec<D>& i) {
        m += s.density()[0](i);
        my += s.density()[0](i) * s.density()[0].center(i)[D - 1];
      });
      height0 = my / m;
    }
  }
  CHECK(psi_builds == 3);
  // buoyant smoke rises: the density's centre of mass moves up
  double m = 0, my = 0, dmax = 0;
  s.density()[0].for_each([&](const IVec<D>& i) {
    m += s.density()[0](i);
    my += s.density()[0](i) * s.density()[0].center(i)[D - 1];
    dmax = std::max(dmax, s.density()[0](i));
  });
  CHECK(my / m > height0);
  CHECK(dmax <= 1.0 + 1e-12); // MacCormack with clamping: no overshoot above the source value
  CHECK(s.particles().size() > 400);
  // stage report: every stage present; psi construction ran for the 3 builder steps only
  const auto& t = s.timer();
  for (const char* st : {"sources", "forces", "projection", "extrapolation", "psi construction",
                         "particle advection", "scalar advection", "velocity advection"})
    CHECK(t.has(st));
  CHECK(t.at("psi construction").calls == 3);
  CHECK(t.at("psi construction").skipped == 3);
  CHECK(t.at("projection").iterations > 0);
  const std::string js = stage_report_json(t, s.steps(), {{"particles", double(s.particles().size())}});
  CHECK(js.find("\"psi construction\": {\"seconds\"") != std::string::npos);
  CHECK(js.find("\"particles\": ") != std::string::npos);
  CHECK(js.find("\"steps\": 6") != std::string::npos);
}

TEST_CASE_TEMPLATE("smoke solver rejects bad input with typed errors", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const auto lat = anydim::test::box_lattice<D>(8);
  SmokeConfig<D> cfg{lat};
  std::string msg;
  try {
    SmokeSolver<D> s(cfg, Box<D>(Vec<D>::Constant(-1.0), Vec<D>::Constant(2.0)));
  } catch (const input_error& e) {
    msg = e.what();
  }
  CHECK(msg.find("covers the whole domain") != std::string::npos);
  SmokeConfig<D> in{lat};
  in.walls.set(0, 0, WallType::inflow);
  in.wall_velocity[0][0] = 2.0;
  msg.clear();
  try {
    SmokeSolver<D> s(in);
  } catch (const input_error& e) {
    msg = e.what();
  }
  CHECK(msg.find("unsolvable") != std::string::npos);
  SmokeSolver<D> ok(cfg);
  CHECK_THROWS_AS(ok.step(0.0), input_error);
  CHECK_THROWS_AS(ok.step(std::numeric_limits<double>::infinity()), input_error);
  NodeField<D> bad(lat, 0, 1.0);
  IVec<D> j{};
  bad[0](j) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(NodeLevelSet<D>{bad}, input_error);
  SmokeConfig<D> other{anydim::test::box_lattice<D>(4)};
  CHECK_THROWS_AS(SmokeSolver<D>(other, NodeLevelSet<D>::sample(lat, obstacle<D>())), input_error);
}

TEST_CASE_TEMPLATE(
    "Curl-Flow plugs into the particle stage: built from the projected fluxes, pointwise divergence free", T,
    Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  for (bool with_solid : {false, true}) {
    auto cfg = plume_config<D>(D == 2 ? 16 : 8);
    std::unique_ptr<SmokeSolver<D>> s = with_solid ? std::make_unique<SmokeSolver<D>>(cfg, obstacle<D>())
                                                   : std::make_unique<SmokeSolver<D>>(cfg);
    CurlFlowInterpolation<D, 2> curl(cfg.lattice, cfg.walls);
    double worst_div = 0.0, speed = 0.0;
    auto checked = [&](const InterpolantContext<D>& c) {
      auto f = curl(c);
      for (std::size_t k = 0; k < s->particles().size(); k += 7) {
        const Vec<D> x = s->particles().position[k];
        worst_div = std::max(worst_div, std::abs(f.jacobian(x).trace()));
        speed = std::max(speed, f.velocity(x).norm());
      }
      return f;
    };
    for (int k = 0; k < 3; ++k)
      s->step(0.04, checked);
    CHECK(s->timer().at("psi construction").calls == 3); // emitters run first: particles every step
    CHECK(speed > 0.0);
    // analytic divergence of Curl-Flow vanishes to round-off (mixed partials cancel; §11, §12)
    CHECK(worst_div < 1e-9 * std::max(1.0, speed) * cfg.lattice.cells(0));
    CHECK(s->particles().size() > 0);
  }
}
