#pragma once
// A SceneSpec simulated: the connected model of its mesh (ConnectedModel<>, every connection kind the
// standard parts produce, incremental angles: the anydim::precompiled instantiation), implicit Euler
// with the scene's options, fixed and scripted vertices, hard connections as equality constraints, the
// Bridson et al. 2002 contact stage, and the per-frame numbers a runner reports.
//
//   SceneSimulation sim(spec);
//   while (sim.frame() < spec.frames) { FrameReport r = sim.step_frame(); ... }
//   sim.results();          // flat name -> number (frames, ms_per_frame, newton_per_frame, ...)
//   sim.check_outcomes();   // the scene's checks against what the run showed
//
// Fixed vertices are pinned; a rod edge with both ends fixed also has its material angle pinned (a
// clamp). Scripted vertices follow their RigidScript from their rest positions; their rod angles stay
// free. Checks are sampled after every frame (over: all_frames) or at the end.
//
// Checkpoints: save_checkpoint(path) writes the integrator's, the model's and the contact stage's
// state (integrate/checkpoint.hpp, labelled with the scene's name) and this run's own: the frame
// counter, the statistics results() reports (seconds, contact seconds, largest connection gap, Newton
// iterations, contact pairs, largest intersection count) and every check's running state (worst
// value, unwrapped turn and its last angle, the sample at its frame), with dt and steps_per_frame.
// load_checkpoint(path) into a SceneSimulation of the same scene (same variant and --set values)
// restores all of it: the following frames are bit for bit those of the run that wrote it (with
// reuse_factorization on: of that run, which dropped its cached factor at the checkpoint), and
// results() counts the frames of both runs. A checkpoint of another scene is an input_error naming
// the mismatch; a truncated or corrupt file an io_error. results()["state_hash"] identifies the
// state bit for bit (equal hashes of two runs' final states: equal DOFs and velocities).
// Requires anydim::json (ANYDIM_HAS_JSON).
#include <anydim/connect/build.hpp>
#include <anydim/contact/mesh_primitives.hpp>
#include <anydim/contact/response.hpp>
#include <anydim/integrate/checkpoint.hpp>
#include <anydim/integrate/implicit_euler.hpp>
#include <anydim/scene/scene_file.hpp>

#if defined(ANYDIM_HAS_CGAL)
#include <anydim/contact/intersections.hpp>
#endif

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#if defined(ANYDIM_HAS_JSON)
namespace anydim {

/// What one frame (steps_per_frame steps) did.
struct FrameReport {
  int frame = 0;
  double seconds = 0.0;
  int newton_iterations = 0;
  int contact_pairs = 0;  // proximity pairs + CCD hits of the contact stage, all steps of the frame
  int intersections = -1; // exact intersection count after the frame (-1: not checked)
  double contact_seconds = 0.0;
  double constraint_norm = 0.0; // max |C| of the hard connections after the frame (0 without)
};

/// A check's outcome: the value it compared (the worst over the frames for all_frames) and whether
/// it lies within the bounds.
struct CheckOutcome {
  const SceneCheck* check = nullptr;
  double value = 0.0;
  bool passed = false;
  [[nodiscard]] std::string describe() const {
    std::string b;
    if (check->min) b += ">= " + detail::shortest(*check->min);
    if (check->max) b += std::string(b.empty() ? "" : " and ") + "<= " + detail::shortest(*check->max);
    return std::string(passed ? "pass" : "FAIL") + "  " + check->name + " = " + detail::shortest(value) +
           " (wants " + b + (check->relative ? ", relative to the start" : "") + "; " + check->reason + ")";
  }
};

class SceneSimulation {
public:
  using Connected = ConnectedModel<>;
  using Model = connected_model_type<>;

  explicit SceneSimulation(const SceneSpec& spec)
      : spec_(&spec),
        cm_(std::make_unique<Connected>(build_connected_model(
            spec.mesh(), spec.connections, spec.build, [&](ElasticScene& s) { edit_scene(spec, s); }))),
        sim_(std::make_unique<ImplicitEuler<Model>>(cm_->model, spec.integrator)) {
    const SimplicialComplex& mesh = spec.mesh();
    rest_ = sim_->dofs();
    std::vector<char> fixed(static_cast<std::size_t>(mesh.vertex_count()), 0);
    for (int v : spec.fixed) {
      sim_->pin_vertex(v);
      fixed[static_cast<std::size_t>(v)] = 1;
    }
    for (int e = 0; e < mesh.count<1>(); ++e) {
      const int a = cm_->scene.rod_edge_of[static_cast<std::size_t>(e)];
      const auto s = mesh.simplex<1>(e);
      if (a >= 0 && fixed[static_cast<std::size_t>(s[0])] && fixed[static_cast<std::size_t>(s[1])])
        sim_->pin_angle(a);
    }
    for (const RigidScript& r : spec.scripts)
      for (int v : r.vertices) {
        const Vec3 x0 = mesh.position(v);
        sim_->script_vertex(v, [&r, x0](double t) { return r.position(x0, t); });
      }
    for (const TwistScript& r : spec.twist_scripts) {
      std::vector<char> in(static_cast<std::size_t>(mesh.vertex_count()), 0);
      for (int v : r.vertices)
        in[static_cast<std::size_t>(v)] = 1;
      int n = 0;
      for (int e = 0; e < mesh.count<1>(); ++e) {
        const int a = cm_->scene.rod_edge_of[static_cast<std::size_t>(e)];
        const auto s = mesh.simplex<1>(e);
        if (a < 0 || !in[static_cast<std::size_t>(s[0])] || !in[static_cast<std::size_t>(s[1])]) continue;
        const double theta0 = sim_->dofs()[cm_->model.layout().angle(a)];
        sim_->script_angle(a, [&r, theta0](double t) { return theta0 + r.angle(t); });
        ++n;
      }
      if (n == 0)
        raise<input_error>(
            "a twist script selects no rod edge (both vertices of a rod edge must be selected)");
    }
    if (constraint_rows(cm_->hard) > 0) sim_->set_constraints(hard_constraints(*cm_));
    if (spec.contact) {
      primitives_ = contact::primitives_from_complex(mesh);
      sim_->set_contact(contact::make_contact(primitives_, cm_->model.mass(), *spec.contact));
    }
    turn_.assign(spec.checks.size(), 0.0);
    last_angle_.assign(spec.checks.size(), 0.0);
    sampled_.assign(spec.checks.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t i = 0; i < spec.checks.size(); ++i)
      if (spec.checks[i].quantity == SceneCheck::Quantity::turn)
        last_angle_[i] = planar_angle(spec.checks[i], sim_->dofs());
    for (std::size_t i = 0; i < spec.checks.size(); ++i) {
      const SceneCheck& c = spec.checks[i];
      const double v0 = quantity(i, sim_->dofs());
      if (c.relative && !(std::abs(v0) > 0))
        raise<input_error>("check \"", c.name, "\" is relative but its quantity is 0 at the start");
      start_.push_back(v0);
      worst_.push_back(c.relative ? 1.0 : v0);
    }
  }

  [[nodiscard]] int frame() const { return frame_; }
  [[nodiscard]] const SceneSpec& spec() const { return *spec_; }
  [[nodiscard]] ImplicitEuler<Model>& integrator() { return *sim_; }
  [[nodiscard]] const ImplicitEuler<Model>& integrator() const { return *sim_; }
  [[nodiscard]] Connected& connected() { return *cm_; }
  [[nodiscard]] const Connected& connected() const { return *cm_; }
  [[nodiscard]] const Eigen::VectorXd& dofs() const { return sim_->dofs(); }

  /// Advances one frame (steps_per_frame steps of dt).
  FrameReport step_frame() {
    FrameReport r;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < spec_->steps_per_frame; ++k) {
      const StepReport s = sim_->step();
      r.newton_iterations += s.newton.iterations;
      r.contact_pairs += s.contact.proximity_pairs;
      for (int h : s.contact.ccd_hits)
        r.contact_pairs += h;
      r.contact_seconds += s.contact_seconds;
      r.constraint_norm = std::max(r.constraint_norm, s.newton.constraint_norm);
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.frame = ++frame_;
#if defined(ANYDIM_HAS_CGAL)
    if (spec_->count_intersections && spec_->contact) {
      std::vector<Vec3> x(static_cast<std::size_t>(spec_->mesh().vertex_count()));
      for (std::size_t v = 0; v < x.size(); ++v)
        x[v] = sim_->position(static_cast<int>(v));
      r.intersections =
          static_cast<int>(contact::count_intersections(primitives_, x, spec_->contact->filter).count());
      max_intersections_ = std::max(max_intersections_, r.intersections);
    }
#endif
    seconds_ += r.seconds;
    contact_seconds_ += r.contact_seconds;
    newton_ += r.newton_iterations;
    contact_pairs_ += r.contact_pairs;
    max_gap_ = std::max(max_gap_, r.constraint_norm);
    for (std::size_t i = 0; i < spec_->checks.size(); ++i) {
      const SceneCheck& c = spec_->checks[i];
      if (c.quantity == SceneCheck::Quantity::turn) { // unwrap: add the step's change in (-pi, pi]
        const double a = planar_angle(c, sim_->dofs());
        double d = a - last_angle_[i];
        d -= 2 * std::numbers::pi * std::round(d / (2 * std::numbers::pi));
        turn_[i] += d;
        last_angle_[i] = a;
      }
      if (c.at_frame && *c.at_frame == frame_) {
        sampled_[i] = value(i, sim_->dofs());
        continue;
      }
      if (c.over == SceneCheck::Over::end || c.quantity == SceneCheck::Quantity::result) continue;
      const double v = value(i, sim_->dofs());
      if (c.over == SceneCheck::Over::maximum || c.over == SceneCheck::Over::minimum) {
        worst_[i] = c.over == SceneCheck::Over::maximum ? std::max(worst_[i], v) : std::min(worst_[i], v);
        continue;
      }
      // the worst value: the one farthest outside (or nearest to leaving) the bounds
      if (c.min && v < worst_[i]) worst_[i] = v;
      if (c.max && !c.min && v > worst_[i]) worst_[i] = v;
      if (c.max && c.min && (v > *c.max || v < *c.min)) worst_[i] = v;
    }
    return r;
  }

  /// Flat name -> number of the run so far.
  [[nodiscard]] std::map<std::string, double> results() const {
    const SimplicialComplex& m = spec_->mesh();
    std::map<std::string, double> out;
    out["frames"] = frame_;
    out["vertices"] = m.vertex_count();
    out["rod_edges"] = static_cast<double>(m.tagged<1>().size());
    out["shell_faces"] = static_cast<double>(m.tagged<2>().size());
    out["tets"] = static_cast<double>(m.tagged<3>().size());
    out["connections"] = static_cast<double>(cm_->connections.connections.size());
    out["dofs"] = static_cast<double>(sim_->dofs().size());
    const double f = std::max(frame_, 1);
    out["seconds"] = seconds_;
    out["ms_per_frame"] = 1e3 * seconds_ / f;
    out["newton_per_frame"] = static_cast<double>(newton_) / f;
    out["contact_pairs_per_frame"] = static_cast<double>(contact_pairs_) / f;
    out["contact_share"] = seconds_ > 0 ? contact_seconds_ / seconds_ : 0.0;
    out["max_connection_gap"] = max_gap_;
    if (spec_->count_intersections && spec_->contact) out["intersections"] = max_intersections_;
    out["final_energy"] = sim_->kinetic_energy() + sim_->potential_energy();
    out["time"] = sim_->time();
    out["state_hash"] = static_cast<double>(state_hash());
    return out;
  }

  /// FNV-1a 64 over the bits of the DOFs and then the velocities, its low 48 bits (exact in a double).
  [[nodiscard]] std::uint64_t state_hash() const {
    const auto& q = sim_->dofs();
    const auto& v = sim_->velocity();
    std::uint64_t h = detail::fnv1a(q.data(), static_cast<std::size_t>(q.size()) * sizeof(double));
    h = detail::fnv1a(v.data(), static_cast<std::size_t>(v.size()) * sizeof(double), h);
    return h & ((std::uint64_t{1} << 48) - 1);
  }

  /// Writes the run's state to `path` (see the header comment); returns the file's size in bytes.
  std::uint64_t save_checkpoint(const std::filesystem::path& path) {
    std::vector<double> x{static_cast<double>(frame_),
                          seconds_,
                          contact_seconds_,
                          max_gap_,
                          static_cast<double>(newton_),
                          static_cast<double>(contact_pairs_),
                          static_cast<double>(max_intersections_),
                          spec_->integrator.dt,
                          static_cast<double>(spec_->steps_per_frame),
                          static_cast<double>(spec_->checks.size())};
    for (const auto* a : {&worst_, &turn_, &last_angle_, &sampled_})
      x.insert(x.end(), a->begin(), a->end());
    return anydim::save_checkpoint(path, *sim_, x, spec_->name);
  }

  /// Restores the run from a checkpoint of this scene (see the header comment); unchanged on error.
  void load_checkpoint(const std::filesystem::path& path) {
    const std::size_t nc = spec_->checks.size();
    ImplicitEuler<Model>& sim = *sim_;
    // the run's own numbers are checked before anything is restored
    const CheckpointHeader h = read_checkpoint_header(path);
    if (h.label != spec_->name)
      raise<input_error>("checkpoint ", path.string(), " is of scene \"", h.label, "\", this run is \"",
                         spec_->name, "\"");
    if (h.extra != run_state_size + 4 * nc)
      raise<input_error>("checkpoint ", path.string(), ": ", h.extra, " run statistics where scene \"",
                         spec_->name, "\" with ", nc, " checks has ", run_state_size + 4 * nc);
    const IntegratorState before = sim.saved_state();
    std::vector<double> model_before(cm_->model.state_size());
    cm_->model.save_state(model_before);
    const std::vector<std::uint64_t> contact_before =
        sim.contact_stage() ? sim.contact_stage()->save_state() : std::vector<std::uint64_t>{};
    const std::vector<double> x = anydim::load_checkpoint(path, sim);
    auto fail = [&](auto&&... what) {
      sim.restore_state(before);
      cm_->model.load_state(model_before);
      if (sim.contact_stage()) sim.contact_stage()->load_state(contact_before);
      raise<input_error>("checkpoint ", path.string(), ": ", what...);
    };
    if (x.size() != run_state_size + 4 * nc || x[9] != static_cast<double>(nc))
      fail("the run statistics do not fit the scene's ", nc, " checks");
    if (x[7] != spec_->integrator.dt || x[8] != static_cast<double>(spec_->steps_per_frame))
      fail("written with dt ", x[7], " and ", x[8], " steps per frame, this run has dt ",
           spec_->integrator.dt, " and ", spec_->steps_per_frame);
    if (!(x[0] >= 0) || x[0] != std::floor(x[0])) fail("frame counter ", x[0], " is not a frame");
    frame_ = static_cast<int>(x[0]);
    seconds_ = x[1];
    contact_seconds_ = x[2];
    max_gap_ = x[3];
    newton_ = static_cast<long>(x[4]);
    contact_pairs_ = static_cast<long>(x[5]);
    max_intersections_ = static_cast<int>(x[6]);
    std::size_t at = run_state_size;
    for (auto* a : {&worst_, &turn_, &last_angle_, &sampled_}) {
      std::copy(x.begin() + static_cast<std::ptrdiff_t>(at), x.begin() + static_cast<std::ptrdiff_t>(at + nc),
                a->begin());
      at += nc;
    }
  }

  /// Every check of the scene against the run so far (call at the end).
  [[nodiscard]] std::vector<CheckOutcome> check_outcomes() const {
    const auto res = results();
    std::vector<CheckOutcome> out;
    for (std::size_t i = 0; i < spec_->checks.size(); ++i) {
      const SceneCheck& c = spec_->checks[i];
      CheckOutcome o{&c, 0.0, false};
      if (c.quantity == SceneCheck::Quantity::result) {
        const auto it = res.find(c.result);
        if (it == res.end())
          raise<input_error>("check \"", c.name, "\": the run has no result \"", c.result, "\"");
        o.value = it->second;
      } else if (c.at_frame) {
        o.value = sampled_[i]; // NaN (a failure) when the run ended before the frame
      } else {
        o.value = c.over == SceneCheck::Over::end ? value(i, sim_->dofs()) : worst_[i];
      }
      o.passed = std::isfinite(o.value) && (!c.min || o.value >= *c.min) && (!c.max || o.value <= *c.max);
      out.push_back(o);
    }
    return out;
  }

  /// Check i's quantity at DOFs q (absolute).
  [[nodiscard]] double quantity(std::size_t i, const Eigen::VectorXd& q) const {
    const SceneCheck& c = spec_->checks[i];
    if (c.quantity == SceneCheck::Quantity::result) return 0.0;
    if (c.quantity == SceneCheck::Quantity::turn)
      return i < turn_.size() ? turn_[i] * 180.0 / std::numbers::pi : 0.0;
    auto comp = [&](const Vec3& x) { return c.component == 3 ? x.norm() : x[c.component]; };
    if (c.quantity == SceneCheck::Quantity::extent) {
      Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
      for (int v : c.vertices) {
        lo = lo.cwiseMin(q.segment<3>(3 * v));
        hi = hi.cwiseMax(q.segment<3>(3 * v));
      }
      return comp(hi - lo);
    }
    const bool displacement = c.quantity == SceneCheck::Quantity::displacement;
    if (c.quantity == SceneCheck::Quantity::max_speed) { // of the integrator's current velocities
      double v = 0.0;
      for (int i : c.vertices)
        v = std::max(v, sim_->velocity().segment<3>(3 * i).norm());
      return v;
    }
    if (c.quantity == SceneCheck::Quantity::minimum || c.quantity == SceneCheck::Quantity::maximum) {
      const double sign = c.quantity == SceneCheck::Quantity::minimum ? 1.0 : -1.0;
      double best = std::numeric_limits<double>::infinity();
      for (int v : c.vertices)
        best = std::min(best, sign * q[3 * v + c.component]);
      return sign * best;
    }
    Vec3 sum = Vec3::Zero();
    for (int v : c.vertices) {
      sum += q.segment<3>(3 * v);
      if (displacement) sum -= rest_.segment<3>(3 * v);
    }
    return comp(sum / static_cast<double>(c.vertices.size()));
  }

private:
  static void edit_scene(const SceneSpec& spec, ElasticScene& s) {
    const auto& table = spec.mesh().material_table();
    for (std::size_t i = 0; i < table.size() && i < s.shell_materials.size(); ++i)
      if (const auto it = spec.shell_settings.find(table[i].name); it != spec.shell_settings.end()) {
        s.shell_materials[i].bending_scale = it->second.bending_scale;
        s.shell_materials[i].tension_field = it->second.tension_field;
      }
  }
  /// The angle of the from -> to vector about the check's axis (in the plane normal to it).
  [[nodiscard]] static double planar_angle(const SceneCheck& c, const Eigen::VectorXd& q) {
    const Vec3 u = c.axis.unitOrthogonal(), w = c.axis.cross(u);
    auto angle = [&](int a, int b) {
      const Vec3 d = q.segment<3>(3 * b) - q.segment<3>(3 * a);
      return std::atan2(d.dot(w), d.dot(u)); // the axial component drops out
    };
    return angle(c.from, c.to) - (c.ref_from >= 0 ? angle(c.ref_from, c.ref_to) : 0.0);
  }
  [[nodiscard]] double value(std::size_t i, const Eigen::VectorXd& q) const {
    const double v = quantity(i, q);
    return spec_->checks[i].relative ? v / start_[i] : v;
  }

  static constexpr std::size_t run_state_size = 10; // save_checkpoint's numbers before the checks'

  const SceneSpec* spec_;
  std::unique_ptr<Connected> cm_;
  std::unique_ptr<ImplicitEuler<Model>> sim_;
  contact::Primitives primitives_;
  Eigen::VectorXd rest_;
  std::vector<double> start_, worst_, turn_, last_angle_, sampled_;
  int frame_ = 0;
  double seconds_ = 0, contact_seconds_ = 0, max_gap_ = 0;
  long newton_ = 0, contact_pairs_ = 0;
  int max_intersections_ = 0;
};

} // namespace anydim
#endif // ANYDIM_HAS_JSON
