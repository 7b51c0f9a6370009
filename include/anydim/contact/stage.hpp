#pragma once
// The contact stage of a time step, as the integrator sees it: a cheap interface (no geometry, no CCD)
// so that integrate/implicit_euler.hpp can hold an optional stage at no compile or run cost when it is
// unused. The concrete stage (contact/response.hpp: proximity repulsion, CCD impulses and rigid impact
// zones after Bridson, Fedkiw and Anderson 2002, "Robust treatment of collisions, contact and friction
// for cloth animation") is built by contact::make_contact and set with ImplicitEuler::set_contact.
//
// Contract of ContactStage::apply(q0, v, fixed, h):
//   q0     the DOF vector at the start of the step (3 position DOFs per vertex first, then any rod
//          angle DOFs, elastic/ DofLayout);
//   v      the candidate velocity of every DOF, (x - q0) / h with x the Newton solution; the stage
//          changes the velocities of position DOFs so that the motion q0 -> q0 + h v is collision
//          free, and never touches angle DOFs or DOFs marked fixed;
//   fixed  per DOF, non-zero for pinned or scripted DOFs: a vertex with a fixed DOF has infinite mass
//          (its prescribed velocity is kept);
//   h      the step.
// It returns a ContactReport and raises anydim::input_error for bad input (sizes, an intersecting start
// state) or anydim::step_error when the fail-safe cannot resolve the step.
//
// State across steps (checkpoints, integrate/checkpoint.hpp): save_state() returns the words that
// load_state() restores so that every later apply() computes bit for bit what the saving stage's
// would; a stage without such state keeps the defaults (no words; load_state rejects any).
#include <anydim/core/errors.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace anydim::contact {

/// What one application of the contact stage did (summed over substeps by the integrator).
struct ContactReport {
  int broad_phase_pairs = 0;      ///< candidate pairs from the BVH, all stages and iterations
  int proximity_pairs = 0;        ///< pairs closer than thickness (+ radii) at the step start
  std::vector<int> ccd_hits;      ///< approaching CCD hits per impulse iteration
  int ccd_queries = 0;            ///< narrow-phase CCD calls (after the distance/velocity cull)
  int impact_zones = 0;           ///< rigid impact zones at the end (0: impulses sufficed)
  int zone_vertices = 0;          ///< vertices moved rigidly by the zones
  int zone_iterations = 0;        ///< re-detections of the rigid impact zone loop
  int iterations = 0;             ///< CCD impulse iterations run
  double proximity_seconds = 0.0; ///< stage a: repulsion and friction
  double ccd_seconds = 0.0;       ///< stage b: CCD impulses
  double zone_seconds = 0.0;      ///< stage c: rigid impact zones
  double seconds = 0.0;           ///< the whole stage

  void accumulate(const ContactReport& o) {
    broad_phase_pairs += o.broad_phase_pairs;
    proximity_pairs += o.proximity_pairs;
    if (ccd_hits.size() < o.ccd_hits.size()) ccd_hits.resize(o.ccd_hits.size(), 0);
    for (std::size_t i = 0; i < o.ccd_hits.size(); ++i)
      ccd_hits[i] += o.ccd_hits[i];
    ccd_queries += o.ccd_queries;
    impact_zones += o.impact_zones;
    zone_vertices += o.zone_vertices;
    zone_iterations += o.zone_iterations;
    iterations += o.iterations;
    proximity_seconds += o.proximity_seconds;
    ccd_seconds += o.ccd_seconds;
    zone_seconds += o.zone_seconds;
    seconds += o.seconds;
  }
};

/// A contact response applied to the candidate velocities of a step (see the header comment).
class ContactStage {
public:
  virtual ~ContactStage() = default;
  virtual ContactReport apply(const Eigen::VectorXd& q0, Eigen::VectorXd& v, const std::vector<char>& fixed,
                              double h) = 0;
  /// The stage's state that crosses steps, as words (see the header comment).
  [[nodiscard]] virtual std::vector<std::uint64_t> save_state() const { return {}; }
  /// Restores what save_state() returned; input_error when the words do not fit this stage.
  virtual void load_state(std::span<const std::uint64_t> words) {
    if (!words.empty())
      raise<input_error>("ContactStage::load_state: ", words.size(), " words for a stage without state");
  }
};

} // namespace anydim::contact
