// Core utilities: typed errors, parallel_for, stage timer.
#include <anydim/core.hpp>

#include <doctest/doctest.h>

#include <atomic>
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
  parallel_for(0, 10007, [&](std::int64_t i) { hits[static_cast<std::size_t>(i)]++; }, 64);
  int bad = 0;
  for (auto& h : hits) bad += (h.load() != 1);
  CHECK(bad == 0);
  parallel_for(5, 5, [&](std::int64_t) { FAIL("empty range ran"); });
}

TEST_CASE("StageTimer accumulates and records skipped stages") {
  StageTimer t;
  {
    auto s = t.scope("projection");
  }
  {
    auto s = t.scope("projection");
  }
  t.skip("psi");
  t.add_iterations("projection", 12);
  CHECK(t.at("projection").calls == 2);
  CHECK(t.at("projection").iterations == 12);
  CHECK(t.at("psi").skipped == 1);
  CHECK(t.stages().size() == 2);
  CHECK(t.total() >= 0.0);
}
