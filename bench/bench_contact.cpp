// Cloth falling onto a fixed tet ball and folding on itself, stepped by ImplicitEuler with and without the
// contact stage (Bridson, Fedkiw and Anderson 2002, "Robust treatment of collisions, contact and
// friction for cloth animation": proximity repulsion, CCD impulses, rigid impact zones). Reports
// ms/frame with contact on and off, the contact stage's share and its per-stage times, pair counts
// per stage, and the intersection count after every step (CGAL exact predicates; must be 0).
// A frame is 1/60 s in 4 implicit Euler steps (--substeps K). --quick: cloth 16 x 16, 40 frames;
// default: 32 x 32, 90 frames (add --n64 and --n128 for 64 x 64 and 128 x 128: the growth with
// resolution). Then the rod pile and the shell on a rod grid of test_response (same sizes in both
// modes; keys pile_*, shell_rods_*). Long runs: --only64 (the 64 x 64 cloth only), --frames N,
// --no-off (skip the contact-off run), --no-hash (skip the spatial-hash run), --no-scenes (skip the
// rod scenes), --progress (a line per 10 frames on stderr; BENCH_CONTACT_FRAMES=1 adds a line per frame).
#include <anydim/contact/response.hpp>
#include <anydim/elastic.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh/generate.hpp>
#include <anydim/mesh/merge.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include "contact_scenes.hpp"
#include "harness.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

using namespace anydim;

namespace {
constexpr double ball_radius = 0.12;

struct Run {
  double seconds = 0, contact_seconds = 0;
  contact::ContactReport contact;
  int max_intersections = 0, frames = 0, max_inside = 0;
  long newton = 0, backtracks = 0, factorizations = 0, regularisations = 0;
  double lowest = 0;
  double max_frame_share = 0; // largest contact stage share of one frame's time
};

void backtracks_add(Run& r, const NewtonReport& n) {
  r.backtracks += n.line_search_backtracks;
  r.factorizations += n.factorizations;
  r.regularisations += n.regularisations;
}

/// One frame of `substeps` steps: accumulates into `r` (time, contact, Newton counts) and, with
/// contact, the largest intersection count after each step. Returns the frame's report.
struct Frame {
  double seconds = 0, contact_seconds = 0;
  int newton = 0, factorizations = 0, backtracks = 0;
};
template <class Sim>
Frame step_frame(Sim& sim, const contact::Primitives& P, int nv, int substeps, bool with_contact, Run& r) {
  Frame fr;
  std::vector<Vec3> x(static_cast<std::size_t>(nv));
  for (int k = 0; k < substeps; ++k) {
    const double t0 = seconds_now();
    const StepReport rep = sim.step();
    fr.seconds += seconds_now() - t0;
    fr.contact_seconds += rep.contact_seconds;
    fr.newton += rep.newton.iterations;
    fr.factorizations += rep.newton.factorizations;
    fr.backtracks += rep.newton.line_search_backtracks;
    r.contact.accumulate(rep.contact);
    r.newton += rep.newton.iterations;
    backtracks_add(r, rep.newton);
    if (with_contact) { // intersection free after every step
      for (int i = 0; i < nv; ++i)
        x[static_cast<std::size_t>(i)] = sim.position(i);
      r.max_intersections = std::max(r.max_intersections, contact::count_intersections(P, x).count());
    }
  }
  r.seconds += fr.seconds;
  r.contact_seconds += fr.contact_seconds;
  ++r.frames;
  return fr;
}

/// Steps `sim` for `frames` frames of one step each (with contact: intersections counted after each).
template <class Sim>
Run run_scene(Sim& sim, const contact::Primitives& P, int nv, int frames, bool with_contact) {
  Run r;
  for (int f = 0; f < frames; ++f)
    step_frame(sim, P, nv, 1, with_contact, r);
  return r;
}

Run run(int n, int frames, int substeps, bool with_contact, bool no_retry, bool progress,
        contact::BroadPhase broad = contact::BroadPhase::bvh, bool reuse_broad_phase = true) {
  GenerateOptions go;
  go.material.young = 2e5;
  go.material.poisson = 0.3;
  go.material.thickness = 1e-3;
  go.material.density = 300.0;
  SimplicialComplex c = make_rectangle_shell(0.6, 0.6, n, n, go);
  // Off-centre over the ball, so that the overhanging side folds onto itself.
  transform_vertices(c, [](const Vec3& p) { return Vec3(p.x() - 0.2, p.y() - 0.3, 0.16); });
  const int nc = c.vertex_count();
  // The obstacle: a fixed tet ball of radius 0.12 (a 10^3 box of tets mapped radially, p -> R p
  // |p|_inf / |p|_2: cube shells onto spheres; 6000 tets, 1200 boundary triangles on the sphere).
  SimplicialComplex ball = make_box_solid(Vec3(-1, -1, -1), Vec3(1, 1, 1), {10, 10, 10}, BoxSplit::six, go);
  transform_vertices(ball, [](const Vec3& p) {
    const double l2 = p.norm();
    return l2 > 0 ? Vec3(p * (ball_radius * p.cwiseAbs().maxCoeff() / l2)) : p;
  });
  merge_into(c, ball, 0.0); // the ball's vertices come after the cloth's (nothing to weld)
  auto model = build_model<MixedParts>(scene_from_mesh(c)); // shells + solids (precompiled)
  IntegratorOptions opt;
  opt.dt = 1.0 / (60.0 * substeps); // a frame is 1/60 s in `substeps` steps
  opt.mass_damping = 0.5;
  opt.newton_tolerance = 1e-5;
  opt.max_newton_iterations = 300;
  // the draped cloth is compressed: retry the exact Hessian at every projected iteration (28.4 -> 16.3
  // Newton iterations per frame on --quick, docs/contact.md); --no-retry: projection stays on per solve
  opt.exact_hessian_retry = no_retry ? 0 : 1;
  ImplicitEuler<decltype(model)> sim(model, opt);
  const int nv = model.layout().vertices;
  for (int v = nc; v < nv; ++v)
    sim.pin_vertex(v);
  contact::ContactOptions co;
  co.thickness = 2e-3;
  co.friction = 0.3;
  co.broad_phase = broad;
  co.reuse_broad_phase = reuse_broad_phase;
  // primitives from the complex: the cloth's triangles and the ball's boundary triangles
  const auto stage = contact::make_contact(c, model.mass(), co);
  const contact::Primitives& P = stage->primitives();
  if (with_contact) sim.set_contact(stage);
  Run r;
  for (int f = 0; f < frames; ++f) {
    const Frame fr = step_frame(sim, P, nv, substeps, with_contact, r);
    int inside = 0; // cloth vertices inside the ball (its boundary triangles are >= 0.99 R from the centre)
    for (int i = 0; i < nc; ++i)
      if (sim.position(i).norm() < 0.98 * ball_radius) ++inside;
    r.max_inside = std::max(r.max_inside, inside);
    r.max_frame_share = std::max(r.max_frame_share, fr.contact_seconds / fr.seconds);
    if (progress && (f + 1) % 10 == 0) // long runs: a line per 10 frames on stderr
      std::fprintf(
          stderr,
          "  n%d frame %d: %.1f ms/frame so far, contact share %.1f %%, max intersections %d, %.1f Newton "
          "iterations and %.1f factorisations per frame\n",
          n, f + 1, 1e3 * r.seconds / r.frames, 100 * r.contact_seconds / r.seconds, r.max_intersections,
          static_cast<double>(r.newton) / r.frames, static_cast<double>(r.factorizations) / r.frames);
    if (std::getenv("BENCH_CONTACT_FRAMES")) // per-frame Newton counts (diagnostics)
      std::fprintf(
          stderr, "    frame %d: %.1f ms, contact %.1f ms, Newton %d, factorisations %d, backtracks %d\n",
          f + 1, 1e3 * fr.seconds, 1e3 * fr.contact_seconds, fr.newton, fr.factorizations, fr.backtracks);
  }
  if (std::getenv("BENCH_CONTACT_STAGES")) // per-stage integrator timer (diagnostics)
    for (const auto& st : sim.timer().stages())
      std::printf("  [%s] %-22s %9.1f ms\n", with_contact ? "on" : "off", st.c_str(),
                  1e3 * sim.timer().at(st).seconds);
  r.lowest = 1e9;
  for (int i = 0; i < nc; ++i)
    r.lowest = std::min(r.lowest, sim.position(i).z());
  return r;
}
/// Builds a contact scene of contact_scenes.hpp (the scenes test_response asserts) as model type
/// `Parts`, pins its obstacle vertices and runs it for the test's step count.
template <class Parts>
Run contact_scene(const bench::ContactScene& cs, bool with_contact) {
  auto model = build_model<Parts>(cs.scene);
  ImplicitEuler<decltype(model)> sim(model, bench::contact_scene_integrator());
  const int nv = model.layout().vertices;
  for (int v : cs.pinned)
    sim.pin_vertex(v);
  const contact::Primitives P = contact::make_primitives(nv, cs.triangles, cs.edges, cs.radii());
  if (with_contact) sim.set_contact(contact::make_contact(P, model.mass(), bench::contact_scene_contact()));
  return run_scene(sim, P, nv, cs.steps, with_contact);
}
Run rod_pile(bool with_contact) {
  return contact_scene<RodParts>(bench::rod_pile_scene(), with_contact);
}
Run shell_on_rods(bool with_contact) {
  return contact_scene<RodShellParts>(bench::shell_on_rods_scene(), with_contact);
}
} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_contact");
  bench::Results res(args);
  std::vector<int> sizes = args.quick ? std::vector<int>{16} : std::vector<int>{32};
  if (args.has("--n64")) sizes.push_back(64);
  if (args.has("--n128")) sizes.push_back(128);
  if (args.has("--only64")) sizes = {64};
  int frames = args.quick ? 40 : 90;
  for (std::size_t i = 0; i + 1 < args.rest.size(); ++i) // --frames N: cloth frames
    if (args.rest[i] == "--frames") frames = std::max(1, std::atoi(args.rest[i + 1].c_str()));
  // --substeps K: each 1/60 s frame in K implicit Euler steps. 4 by default: at 64^2 the first 30
  // frames took 7.2 s per frame in 4 steps against 9 to 30 s in one (a step of 1/60 s after the CCD
  // impulses starts so strained that Newton wanders ~100 iterations through the buckled cloth's
  // states); at 32^2, 60 frames: 512 / 464 / 255 / 267 ms per frame with 1 / 2 / 4 / 8 steps.
  int substeps = 4;
  for (std::size_t i = 0; i + 1 < args.rest.size(); ++i)
    if (args.rest[i] == "--substeps") substeps = std::max(1, std::atoi(args.rest[i + 1].c_str()));
  const bool progress = args.has("--progress"), no_off = args.has("--no-off"),
             scenes = !args.has("--no-scenes");
  const bool no_retry = args.has("--no-retry");
  std::printf("%-8s %8s %10s %10s %8s %9s %9s %9s %8s %8s %6s %6s\n", "cloth", "frames", "off ms/f",
              "on ms/f", "share", "prox ms", "ccd ms", "zone ms", "bp/f", "ccdq/f", "zones", "isect");
  std::printf(
      "(Newton iterations per frame off / on, cloth vertices inside the ball off / on: after the table)\n");
  for (int n : sizes) {
    const Run off = no_off ? Run{} : run(n, frames, substeps, false, no_retry, false);
    const Run on = run(n, frames, substeps, true, no_retry, progress);
    const double F = on.frames;
    const std::string k = "n" + std::to_string(n) + "_";
    std::printf("%-8s %8d %10.2f %10.2f %7.1f%% %9.3f %9.3f %9.3f %8.0f %8.0f %6d %6d\n",
                (std::to_string(n) + "^2").c_str(), frames, 1e3 * off.seconds / std::max(1, off.frames),
                1e3 * on.seconds / F, 100 * on.contact_seconds / on.seconds,
                1e3 * on.contact.proximity_seconds / F, 1e3 * on.contact.ccd_seconds / F,
                1e3 * on.contact.zone_seconds / F, on.contact.broad_phase_pairs / F,
                on.contact.ccd_queries / F, on.contact.impact_zones, on.max_intersections);
    std::printf("         Newton/frame %.1f / %.1f, max vertices inside the ball %d / %d\n",
                static_cast<double>(off.newton) / std::max(1, off.frames), static_cast<double>(on.newton) / F,
                off.max_inside, on.max_inside);
    std::printf("         largest contact share of one frame %.1f %%%s\n", 100 * on.max_frame_share,
                no_off ? " (--no-off: off columns not run)" : "");
    res.set(k + "max_frame_contact_share", on.max_frame_share);
    std::printf("         per frame on: %.1f line-search backtracks, %.1f factorisations, %.1f regularised\n",
                static_cast<double>(on.backtracks) / F, static_cast<double>(on.factorizations) / F,
                static_cast<double>(on.regularisations) / F);
    // the same run with another broad phase (same pairs and trajectory expected; only the time differs)
    auto compare = [&](const Run& other, const char* what, const std::string& key) {
      const bool same = other.contact.broad_phase_pairs == on.contact.broad_phase_pairs &&
                        other.contact.ccd_queries == on.contact.ccd_queries && other.newton == on.newton;
      std::printf(
          "         %s: contact stage %.2f / %.2f ms per frame (%.2fx), same pairs and trajectory: %s\n",
          what, 1e3 * on.contact_seconds / F, 1e3 * other.contact_seconds / F,
          other.contact_seconds / on.contact_seconds, same ? "yes" : "NO");
      res.set(k + key + "_contact_ms_per_frame", 1e3 * other.contact_seconds / F);
      res.set(k + key + "_over_bvh_contact", other.contact_seconds / on.contact_seconds);
      res.set(k + key + "_same_pairs", same ? 1 : 0);
    };
    if (!args.has("--no-hash"))
      compare(run(n, frames, substeps, true, no_retry, false, contact::BroadPhase::hash),
              "broad phase BVH / spatial hash", "hash");
    // the trees built at every broad phase instead of refitted from step to step
    compare(run(n, frames, substeps, true, no_retry, false, contact::BroadPhase::bvh, false),
            "BVH refitted / built per call", "rebuilt");
    int hits = 0;
    for (int h : on.contact.ccd_hits)
      hits += h;
    res.set(k + "frames", frames);
    res.set(k + "off_ms_per_frame", 1e3 * off.seconds / std::max(1, off.frames));
    res.set(k + "on_ms_per_frame", 1e3 * on.seconds / F);
    res.set(k + "contact_share", on.contact_seconds / on.seconds);
    res.set(k + "proximity_ms_per_frame", 1e3 * on.contact.proximity_seconds / F);
    res.set(k + "ccd_ms_per_frame", 1e3 * on.contact.ccd_seconds / F);
    res.set(k + "zone_ms_per_frame", 1e3 * on.contact.zone_seconds / F);
    res.set(k + "broad_phase_pairs_per_frame", on.contact.broad_phase_pairs / F);
    res.set(k + "proximity_pairs_per_frame", on.contact.proximity_pairs / F);
    res.set(k + "ccd_queries_per_frame", on.contact.ccd_queries / F);
    res.set(k + "ccd_impulses", hits);
    res.set(k + "impact_zones", on.contact.impact_zones);
    res.set(k + "max_intersections", on.max_intersections);
    res.set(k + "lowest_z_on", on.lowest);
    res.set(k + "newton_per_frame_off", static_cast<double>(off.newton) / std::max(1, off.frames));
    res.set(k + "newton_per_frame_on", static_cast<double>(on.newton) / F);
    res.set(k + "max_inside_ball_off", off.max_inside);
    res.set(k + "max_inside_ball_on", on.max_inside);
    res.set(k + "lowest_z_off", off.lowest);
  }
  // Rod and shell scenes (fixed sizes, also in --quick): the test_response scenes.
  std::printf("\n%-14s %6s %10s %10s %8s %9s %9s %9s %8s %8s %8s %6s %6s\n", "scene", "frames", "off ms/f",
              "on ms/f", "share", "prox ms", "ccd ms", "zone ms", "bp/f", "proxp/f", "ccdq/f", "zones",
              "isect");
  for (const char* name : {"pile", "shell_rods"}) {
    if (!scenes) break;
    const bool pile = std::string(name) == "pile";
    const Run off = pile ? rod_pile(false) : shell_on_rods(false);
    const Run on = pile ? rod_pile(true) : shell_on_rods(true);
    const double F = on.frames;
    std::printf("%-14s %6d %10.2f %10.2f %7.1f%% %9.3f %9.3f %9.3f %8.0f %8.0f %8.0f %6d %6d\n", name,
                on.frames, 1e3 * off.seconds / std::max(1, off.frames), 1e3 * on.seconds / F,
                100 * on.contact_seconds / on.seconds, 1e3 * on.contact.proximity_seconds / F,
                1e3 * on.contact.ccd_seconds / F, 1e3 * on.contact.zone_seconds / F,
                on.contact.broad_phase_pairs / F, on.contact.proximity_pairs / F, on.contact.ccd_queries / F,
                on.contact.impact_zones, on.max_intersections);
    const std::string k = std::string(name) + "_";
    res.set(k + "frames", on.frames);
    res.set(k + "off_ms_per_frame", 1e3 * off.seconds / std::max(1, off.frames));
    res.set(k + "on_ms_per_frame", 1e3 * on.seconds / F);
    res.set(k + "contact_share", on.contact_seconds / on.seconds);
    res.set(k + "broad_phase_pairs_per_frame", on.contact.broad_phase_pairs / F);
    res.set(k + "proximity_pairs_per_frame", on.contact.proximity_pairs / F);
    res.set(k + "ccd_queries_per_frame", on.contact.ccd_queries / F);
    res.set(k + "impact_zones", on.contact.impact_zones);
    res.set(k + "max_intersections", on.max_intersections);
    res.set(k + "newton_per_frame_off", static_cast<double>(off.newton) / std::max(1, off.frames));
    res.set(k + "newton_per_frame_on", static_cast<double>(on.newton) / F);
  }
  res.write();
  return 0;
}
