// Checkpoints (integrate/checkpoint.hpp, SceneSimulation::save_checkpoint / load_checkpoint): a mixed
// rod + shell + solid scene with point and curve connections and a twisted rod runs 30 frames
// straight, and 12 frames, a checkpoint, a fresh SceneSimulation loading it, 18 frames: DOFs (angles
// included), velocities, the model's frame / twist / incremental-angle state and the run's results
// are bitwise equal (memcmp), soft, with a hard connection (multipliers), with a cloth falling on it
// under the contact stage, and with reuse_factorization (against the run that wrote the checkpoint,
// which dropped its factor there). A checkpoint of another scene or model is an input_error naming the
// mismatch; a truncated, corrupt or foreign file an io_error, and a failed load changes nothing.
#include <anydim/mesh/io/pvd.hpp>
#include <anydim/precompiled/elastic.hpp>
#include <anydim/scene.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <numbers>
#include <numeric>
#include <string>
#include <type_traits>
#include <vector>

#if defined(ANYDIM_HAS_JSON)
using namespace anydim;
namespace fs = std::filesystem;

namespace {
// A foam box (2 x 1 x 1 cells) whose y = 0 face is a shell skin and whose top back edge is a wire rod,
// with a rod arm (another material: another component) from its corner whose last edge is twisted by
// 90 degrees over 0.3 s: a rod-solid curve connection, a point connection of the arm, the wire and the
// solid, a shell-solid surface; DER joints with a changing reference twist.
const char* mixed_scene = R"({
  "name": "ckpt_mixed",
  "materials": {
    "foam": {"young": 1e5, "poisson": 0.3, "density": 100},
    "skin": {"young": 1e6, "poisson": 0.3, "density": 200, "thickness": 0.002},
    "wire": {"young": 1e9, "poisson": 0.3, "density": 1000, "rod_radius": 0.003},
    "arm": {"young": 1e9, "poisson": 0.3, "density": 1000, "rod_radius": 0.003},
    "cloth": {"young": 1e5, "poisson": 0.3, "density": 200, "thickness": 0.001}
  },
  "meshes": [
    {"name": "box", "generator": "box", "min": [0, 0, 0], "max": [0.2, 0.1, 0.1], "cells": [2, 1, 1],
     "split": "six", "material": "foam"},
    {"name": "arm", "generator": "polyline", "material": "arm",
     "points": [[0.2, 0.1, 0.1], [0.28, 0.1, 0.1], [0.36, 0.1, 0.1], [0.44, 0.1, 0.1]]}
  ],
  "tags": [
    {"select": {"mesh": "box", "box": {"min": [0, 0, 0], "max": [0.2, 0, 0.1]}}, "model": "shell",
     "boundary_only": true, "material": "skin"},
    {"select": {"mesh": "box", "box": {"min": [0, 0.1, 0.1], "max": [0.2, 0.1, 0.1]}}, "model": "rod",
     "material": "wire"}
  ],
  "connections": {"all": {"twist_stiffness": 0.5, "bending_stiffness": 0.5, "curve_stiffness": 5}},
  "twist_scripts": [
    {"select": {"mesh": "arm", "box": {"min": [0.35, 0.09, 0.09], "max": [0.45, 0.11, 0.11]}},
     "keyframes": [{"time": 0.3, "degrees": 90}]}
  ],
  "simulation": {"dt": 0.01, "frames": 30, "mass_damping": 0.2},
  "ground": {"height": 0, "stiffness": 10000}
})";

nlohmann::json mixed() {
  return parse_json_text(mixed_scene);
}
/// The mixed scene with a 4 x 4 cloth 2 cm above the box, falling onto it with the contact stage.
nlohmann::json with_cloth() {
  nlohmann::json j = mixed();
  j["meshes"].push_back(parse_json_text(R"({"name": "cloth", "generator": "rectangle", "size": [0.3, 0.3],
      "cells": [4, 4], "material": "cloth", "transform": {"translate": [-0.05, -0.1, 0.12]}})"));
  j["contact"] = parse_json_text(R"({"thickness": 0.002, "friction": 0.2})");
  return j;
}

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / "anydim_test_checkpoint";
  fs::create_directories(d);
  return d;
}

struct Outcome {
  Eigen::VectorXd q, v;
  std::vector<double> model_state;
  std::map<std::string, double> results;
  long steps = 0;
  double time = 0;
};
Outcome outcome(SceneSimulation& sim) {
  Outcome o{sim.dofs(), sim.integrator().velocity(), {}, sim.results(), 0, sim.integrator().time()};
  o.model_state.resize(sim.connected().model.state_size());
  sim.connected().model.save_state(o.model_state);
  o.steps = static_cast<long>(sim.integrator().steps());
  return o;
}
template <class V>
bool same_bits(const V& a, const V& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(double)) == 0;
}
/// Bitwise equality of everything that depends on the state (timings excepted).
void check_same(const Outcome& a, const Outcome& b) {
  CHECK(same_bits(a.q, b.q));
  CHECK(same_bits(a.v, b.v));
  CHECK(same_bits(a.model_state, b.model_state));
  CHECK(a.steps == b.steps);
  CHECK(std::memcmp(&a.time, &b.time, sizeof(double)) == 0);
  for (const char* k : {"frames", "state_hash", "final_energy", "newton_per_frame", "contact_pairs_per_frame",
                        "max_connection_gap", "time"}) {
    INFO(k);
    CHECK(std::memcmp(&a.results.at(k), &b.results.at(k), sizeof(double)) == 0);
  }
}

/// `total` frames; with a checkpoint path, writes it after frame `at` and goes on.
Outcome straight(const SceneSpec& s, int total, const fs::path& ckpt = {}, int at = 0) {
  SceneSimulation sim(s);
  while (sim.frame() < total) {
    (void)sim.step_frame();
    if (!ckpt.empty() && sim.frame() == at) CHECK(sim.save_checkpoint(ckpt) > 0);
  }
  return outcome(sim);
}
/// A fresh simulation of s loading ckpt, run on to `total` frames.
Outcome resumed(const SceneSpec& s, const fs::path& ckpt, int total, int expect_frame) {
  SceneSimulation sim(s);
  sim.load_checkpoint(ckpt);
  CHECK(sim.frame() == expect_frame);
  while (sim.frame() < total)
    (void)sim.step_frame();
  return outcome(sim);
}

std::vector<char> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_bytes(const fs::path& p, const std::vector<char>& b, std::size_t n) {
  std::ofstream o(p, std::ios::binary | std::ios::trunc);
  o.write(b.data(), static_cast<std::streamsize>(n));
}
} // namespace

TEST_CASE("checkpoint: a mixed rod / shell / solid scene resumes bit for bit") {
  const SceneSpec s = read_scene(mixed());
  const fs::path ckpt = temp_dir() / "mixed_12.ckpt";
  const Outcome a = straight(s, 30);
  const Outcome w = straight(s, 30, ckpt, 12); // writes the checkpoint, goes on
  const Outcome b = resumed(s, ckpt, 30, 12);
  check_same(a, b);
  check_same(a, w); // writing a checkpoint changes nothing (reuse_factorization off)
  CHECK(a.results.at("frames") == 30);
  CHECK(b.steps == 30);
  // the scene exercises what the checkpoint must carry
  SceneSimulation sim(s);
  const auto& cl = sim.connected().connections;
  CHECK(cl.count(ConnectionType::point) == 1);
  CHECK(cl.count(ConnectionType::curve) == 1);
  CHECK(sim.connected().connection_stencils() >= 3);
  const auto& m = sim.connected().model;
  const auto sizes = m.state_sizes();
  CHECK(sizes[0] == 6 * static_cast<std::size_t>(m.layout().angles));     // rod frames
  CHECK(m.state_size() > sizes[0] + m.term<DiscreteElasticRod>().size()); // and connection angles
  // the scripted edge's angle is 90 degrees on from 0.3 s (linear keyframes); no free one turned more
  double turned = 0;
  for (int e = 0; e < m.layout().angles; ++e)
    turned = std::max(turned, std::abs(b.q[m.layout().angle(e)] - m.initial_dofs()[m.layout().angle(e)]));
  CHECK(turned == doctest::Approx(std::numbers::pi / 2).epsilon(1e-9));
  std::vector<double> rest(m.state_size());
  m.save_state(rest);
  CHECK(!same_bits(rest, b.model_state)); // frames, twists, angles moved
}

TEST_CASE("checkpoint: with a hard connection, with contact, with factorisation reuse") {
  const fs::path ckpt = temp_dir() / "variant_12.ckpt";
  SUBCASE("hard rod-solid point connection: the multipliers carry over") {
    nlohmann::json j = mixed();
    j["connections"]["overrides"] =
        parse_json_text(R"([{"type": "point", "pair": "rod-solid", "hard": true}])");
    const SceneSpec s = read_scene(j);
    SceneSimulation probe(s);
    for (int f = 0; f < 2; ++f)
      (void)probe.step_frame();
    CHECK(probe.integrator().multipliers().size() > 0);
    const Outcome a = straight(s, 30);
    (void)straight(s, 12, ckpt, 12);
    check_same(a, resumed(s, ckpt, 30, 12));
  }
  SUBCASE("a cloth falling onto the box with the contact stage") {
    const SceneSpec s = read_scene(with_cloth());
    const Outcome a = straight(s, 30);
    (void)straight(s, 12, ckpt, 12);
    const Outcome b = resumed(s, ckpt, 30, 12);
    check_same(a, b);
    CHECK(a.results.at("contact_pairs_per_frame") > 0); // the cloth reached the box
  }
  SUBCASE("reuse_factorization: equal to the run that wrote the checkpoint (and dropped its factor)") {
    nlohmann::json j = mixed();
    j["simulation"]["reuse_factorization"] = true;
    const SceneSpec s = read_scene(j);
    const Outcome w = straight(s, 30, ckpt, 12);
    const Outcome b = resumed(s, ckpt, 30, 12);
    check_same(w, b);
    SceneSimulation sim(s);
    for (int f = 0; f < 3; ++f)
      (void)sim.step_frame();
    const auto stages = sim.integrator().timer().stages();
    CHECK(std::find(stages.begin(), stages.end(), "reused-factor CG") != stages.end());
  }
}

TEST_CASE("checkpoint: the saved parts matter (each restored from a fresh model instead diverges)") {
  const fs::path ckpt = temp_dir() / "parts.ckpt";
  // a fresh simulation of s loads the checkpoint written after frame `at`, then spoil(sim, the fresh
  // model's state), then runs to frame 30: true when its DOFs differ from `ref`'s (or a step fails)
  auto diverges = [&](const SceneSpec& s, const Outcome& ref, auto&& spoil) {
    SceneSimulation sim(s);
    std::vector<double> fresh(sim.connected().model.state_size());
    sim.connected().model.save_state(fresh);
    sim.load_checkpoint(ckpt);
    spoil(sim, fresh);
    try {
      while (sim.frame() < 30)
        (void)sim.step_frame();
    } catch (const step_error&) {
      return true;
    }
    return !same_bits(sim.dofs(), ref.q);
  };
  // the model state's parts [first, last) taken from `fresh`; returns the largest change
  auto reset_parts = [](SceneSimulation& sim, const std::vector<double>& fresh, std::size_t first,
                        std::size_t last) {
    auto& m = sim.connected().model;
    std::vector<double> st(m.state_size());
    m.save_state(st);
    const auto sizes = m.state_sizes();
    const auto b =
        std::accumulate(sizes.begin(), sizes.begin() + static_cast<std::ptrdiff_t>(first), std::size_t{0});
    const auto e =
        std::accumulate(sizes.begin(), sizes.begin() + static_cast<std::ptrdiff_t>(last), std::size_t{0});
    double largest = 0;
    for (std::size_t k = b; k < e; ++k)
      largest = std::max(largest, std::abs(st[k] - fresh[k]));
    std::copy(fresh.begin() + static_cast<std::ptrdiff_t>(b), fresh.begin() + static_cast<std::ptrdiff_t>(e),
              st.begin() + static_cast<std::ptrdiff_t>(b));
    m.load_state(st);
    return largest;
  };
  auto nothing = [](SceneSimulation&, const std::vector<double>&) {};

  // four turns of the arm's end over 0.3 s with a weak junction twist: by frame 24 the junction's
  // twist angle is more than pi from its rest value, where the incremental angle's 2 pi multiple (all
  // that delta_old decides, connect/frame.hpp) differs
  nlohmann::json j = mixed();
  j["twist_scripts"][0]["keyframes"][0]["degrees"] = 1440;
  j["connections"]["all"]["twist_stiffness"] = 1e-3;
  const SceneSpec s = read_scene(j);
  const Outcome a = straight(s, 30, ckpt, 24);
  CHECK(!diverges(s, a, nothing));
  // the rod frames' time-parallel reference directors (part 0)
  CHECK(diverges(s, a, [&](SceneSimulation& sim, const std::vector<double>& f) {
    CHECK(reset_parts(sim, f, 0, 1) > 0);
  }));
  // the connections' incremental angles: every part after the DER term's (the model's own terms)
  std::size_t der = 0, parts = 1;
  SceneSimulation probe(s);
  probe.connected().model.for_each_term([&](const auto& t) {
    if constexpr (std::is_same_v<std::decay_t<decltype(t)>, DiscreteElasticRod>) der = parts;
    ++parts;
  });
  REQUIRE(der > 0);
  CHECK(diverges(s, a, [&](SceneSimulation& sim, const std::vector<double>& f) {
    CHECK(reset_parts(sim, f, der + 1, parts) > std::numbers::pi);
  }));
  // the hard constraints' multipliers (the next constrained solve's warm start)
  j = mixed();
  j["connections"]["overrides"] =
      parse_json_text(R"([{"type": "point", "pair": "rod-solid", "hard": true}])");
  const SceneSpec h = read_scene(j);
  const Outcome b = straight(h, 30, ckpt, 24);
  CHECK(!diverges(h, b, nothing));
  CHECK(diverges(h, b, [](SceneSimulation& sim, const std::vector<double>&) {
    IntegratorState st = sim.integrator().saved_state();
    CHECK(st.multipliers.size() > 0);
    st.multipliers.resize(0);
    sim.integrator().restore_state(st);
  }));
}

TEST_CASE("checkpoint: another scene is an input_error, a damaged file an io_error, nothing changes") {
  const fs::path dir = temp_dir();
  const SceneSpec s = read_scene(mixed());
  const fs::path ckpt = dir / "mixed_3.ckpt";
  (void)straight(s, 3, ckpt, 3);
  const std::vector<char> good = bytes_of(ckpt);
  const CheckpointHeader h = read_checkpoint_header(ckpt);
  CHECK(h.label == "ckpt_mixed");
  CHECK(h.header_bytes + h.payload_bytes == good.size());

  SceneSimulation sim(s);
  const Eigen::VectorXd q0 = sim.dofs();
  auto unchanged = [&] {
    CHECK(sim.frame() == 0);
    CHECK(same_bits(sim.dofs(), q0));
    CHECK(sim.integrator().time() == 0.0);
  };
  auto input_error_saying = [&](const fs::path& p, const std::string& what) {
    try {
      sim.load_checkpoint(p);
      FAIL("no error loading ", p.string());
    } catch (const input_error& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(what) != std::string::npos);
    }
    unchanged();
  };
  SUBCASE("another scene, another model, another dt") {
    // the cloth scene (same name): a count differs
    const SceneSpec c = read_scene(with_cloth());
    const fs::path other = dir / "cloth_2.ckpt";
    (void)straight(c, 2, other, 2);
    input_error_saying(other, "vertices");
    // another name
    nlohmann::json j = mixed();
    j["name"] = "other";
    const SceneSpec o = read_scene(j);
    const fs::path named = dir / "other_2.ckpt";
    (void)straight(o, 2, named, 2);
    input_error_saying(named, "is of scene \"other\"");
    // the same topology, another density: the fingerprint (lumped masses)
    j = mixed();
    j["materials"]["foam"]["density"] = 120;
    const SceneSpec d = read_scene(j);
    const fs::path dense = dir / "dense_2.ckpt";
    (void)straight(d, 2, dense, 2);
    input_error_saying(dense, "fingerprint");
    // a fixed vertex more
    j = mixed();
    j["fixed"] = parse_json_text(R"({"mesh": "box", "nearest": [0, 0, 0]})");
    const SceneSpec f = read_scene(j);
    const fs::path fixed = dir / "fixed_2.ckpt";
    (void)straight(f, 2, fixed, 2);
    input_error_saying(fixed, "fixed DOFs");
    // another dt: the model is the same, the run is not
    j = mixed();
    j["simulation"]["dt"] = 0.005;
    const SceneSpec t = read_scene(j);
    const fs::path dt = dir / "dt_2.ckpt";
    (void)straight(t, 2, dt, 2);
    input_error_saying(dt, "dt");
  }
  SUBCASE("truncated, corrupt, foreign, missing") {
    const fs::path bad = dir / "bad.ckpt";
    std::vector<std::size_t> cuts{0,
                                  7,
                                  8,
                                  12,
                                  20,
                                  60,
                                  h.header_bytes - 1,
                                  h.header_bytes,
                                  h.header_bytes + 5,
                                  good.size() / 2,
                                  good.size() - 1};
    int raised = 0;
    for (std::size_t n : cuts) {
      write_bytes(bad, good, n);
      try {
        sim.load_checkpoint(bad);
      } catch (const io_error& e) {
        ++raised;
        INFO(n, ": ", e.what());
        CHECK(std::string(e.what()).find(bad.string()) != std::string::npos);
      }
      unchanged();
    }
    CHECK(raised == static_cast<int>(cuts.size()));
    auto io_error_saying = [&](std::vector<char> b, const std::string& what) {
      write_bytes(bad, b, b.size());
      try {
        sim.load_checkpoint(bad);
        FAIL("no error");
      } catch (const io_error& e) {
        INFO(e.what());
        CHECK(std::string(e.what()).find(what) != std::string::npos);
      }
      unchanged();
    };
    std::vector<char> b = good;
    b[h.header_bytes + 100] ^= 0x10; // a payload bit
    io_error_saying(b, "checksum");
    b = good;
    b.push_back(0);
    io_error_saying(b, "trailing");
    b = good;
    b[0] = 'X';
    io_error_saying(b, "not an anydim checkpoint");
    b = good;
    b[8] = 9; // version
    io_error_saying(b, "version");
    CHECK_THROWS_AS(sim.load_checkpoint(dir / "no_such.ckpt"), io_error);
    unchanged();
    // the good file still loads
    sim.load_checkpoint(ckpt);
    CHECK(sim.frame() == 3);
  }
}

TEST_CASE("checkpoint: the contact stage's excluded pairs and the model's parts round-trip") {
  const SceneSpec s = read_scene(with_cloth());
  SceneSimulation sim(s);
  auto& stage = *sim.integrator().contact_stage();
  const std::vector<std::uint64_t> w{
      1, 2, 1, contact::PairSkip::key(3, 4), contact::PairSkip::key(1, 9), contact::PairSkip::key(2, 5)};
  stage.load_state(w);
  std::vector<std::uint64_t> back = stage.save_state();
  CHECK(back.size() == w.size());
  CHECK(back[0] == 1);
  CHECK(std::is_sorted(back.begin() + 3, back.begin() + 5));
  const auto& skip = static_cast<contact::BridsonContact&>(stage).skipped();
  CHECK(skip.skips(false, 3, 4));
  CHECK(skip.skips(false, 1, 9));
  CHECK(skip.skips(true, 5, 2));
  CHECK_THROWS_AS(stage.load_state(std::vector<std::uint64_t>{1, 2, 0, 7}), input_error);
  CHECK_THROWS_AS(stage.load_state(std::vector<std::uint64_t>{2, 0, 0}), input_error);
  // the model's state parts: a wrong total is an input_error naming both sizes
  auto& m = sim.connected().model;
  std::vector<double> st(m.state_size() + 1);
  CHECK_THROWS_AS(m.save_state(st), input_error);
  CHECK_THROWS_AS(m.load_state(st), input_error);
  st.pop_back();
  m.save_state(st);
  m.load_state(st);
  std::vector<double> again(st.size());
  m.save_state(again);
  CHECK(same_bits(st, again));
}

TEST_CASE("PvdWriter resumes a collection: entries before the time are kept, later ones dropped") {
  const fs::path dir = temp_dir() / "pvd";
  fs::remove_all(dir);
  {
    PvdWriter p(dir, "run");
    p.add(0.0, "run/f_0.vtu");
    p.add(0.1, "run/f_1 & <1>.vtu");
    p.add(0.2, "run/f_2.vtu");
  }
  PvdWriter r(dir, "run", PvdWriter::Resume{0.2});
  REQUIRE(r.size() == 2);
  CHECK(r.entries()[0].first == 0.0);
  CHECK(r.entries()[1].first == 0.1);
  CHECK(r.entries()[1].second == "run/f_1 & <1>.vtu");
  r.add(0.2, "run/f_2.vtu");
  const PvdWriter again(dir, "run", PvdWriter::Resume{1.0});
  CHECK(again.size() == 3);
  // a missing collection starts empty; a broken one is an io_error naming it
  CHECK(PvdWriter(dir, "fresh", PvdWriter::Resume{1.0}).size() == 0);
  {
    std::ofstream o(dir / "broken.pvd");
    o << "<VTKFile><Collection><DataSet timestep=\"x\" file=\"a.vtu\"/></Collection></VTKFile>";
  }
  CHECK_THROWS_AS(PvdWriter(dir, "broken", PvdWriter::Resume{1.0}), io_error);
}
#endif
