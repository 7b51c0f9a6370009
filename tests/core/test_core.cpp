// Core utilities: typed errors, parallel_for, stage timer, all_finite.
#include <anydim/core.hpp>

#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

using namespace anydim;

TEST_CASE("typed errors carry what and where") {
  try {
    raise<input_error>("mesh: triangle ", 12, " is degenerate");
    FAIL("raise returned");
  } catch (const error& e) {
    CHECK(std::string(e.what()) == "mesh: triangle 12 is degenerate");
  }
  CHECK_THROWS_AS(require_finite(std::nan(""), "density"), input_error);
  CHECK_NOTHROW(require_finite(1.0, "density"));
  CHECK_THROWS_AS(raise<solver_error>("cg"), solver_error);
}

TEST_CASE("parallel_for visits every index exactly once") {
  std::vector<std::atomic<int>> hits(10007);
  parallel_for(
      0, 10007, [&](std::int64_t i) { hits[static_cast<std::size_t>(i)]++; }, 64);
  int bad = 0;
  for (auto& h : hits)
    bad += (h.load() != 1);
  CHECK(bad == 0);
  parallel_for(5, 5, [&](std::int64_t) { FAIL("empty range ran"); });
}

TEST_CASE("StageTimer accumulates and records skipped stages") {
  StageTimer t;
  { auto s = t.scope("projection"); }
  { auto s = t.scope("projection"); }
  t.skip("psi");
  t.add_iterations("projection", 12);
  CHECK(t.at("projection").calls == 2);
  CHECK(t.at("projection").iterations == 12);
  CHECK(t.at("psi").skipped == 1);
  CHECK(t.stages().size() == 2);
  CHECK(t.total() >= 0.0);
}

TEST_CASE("all_finite: false exactly when an entry is NaN or infinite") {
  Eigen::Matrix<double, 12, 12> m = Eigen::Matrix<double, 12, 12>::Constant(-0.0);
  CHECK(all_finite(m));
  m(3, 7) = std::numeric_limits<double>::max(); // the largest finite values: 0 * x is still 0
  m(0, 0) = -std::numeric_limits<double>::max();
  m(11, 11) = std::numeric_limits<double>::denorm_min();
  CHECK(all_finite(m));
  CHECK(m.allFinite());
  for (double bad : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                     std::numeric_limits<double>::quiet_NaN()})
    for (const auto& [r, c] : {std::pair{0, 0}, std::pair{5, 9}, std::pair{11, 11}}) {
      Eigen::Matrix<double, 12, 12> b = m;
      b(r, c) = bad;
      CHECK_FALSE(all_finite(b));
      CHECK_FALSE(b.allFinite()); // agrees with Eigen's
    }
  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(7, -1.0, 1.0);
  CHECK(all_finite(v));
  CHECK(all_finite(Eigen::VectorXd(0))); // empty: nothing non-finite
  CHECK_FALSE(all_finite(Eigen::Vector3d(1.0, std::nan(""), 2.0)));
}
