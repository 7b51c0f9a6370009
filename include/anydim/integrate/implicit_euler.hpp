#pragma once
// Implicit Euler in the dx form of eq. 4.2, solved by Newton on the incremental potential
// (docs/design.md §1.8; thesis ch. 4 intro and §5.3).
//
// With x = x_n + dx, one step minimises
//   Phi(dx) = 1/(2h^2) (dx - h v_n)^T M (dx - h v_n)           inertia
//           + alpha/(2h) dx^T M dx + beta/(2h) dx^T K_n dx      Rayleigh damping (mass, stiffness)
//           + E(x_n + dx) - f_ext . (x_n + dx) + E_contact
// whose stationarity condition is M dx = h M v_n + h^2 (f(x_{n+1}) + damping); the first Newton
// iterate from dx = 0 is exactly eq. 4.2, (M - h^2 df/dx) dx = h M v_n + h^2 f_n (with alpha = beta = 0).
// K_n is the PSD-projected elastic Hessian at the start of the step (the Rayleigh stiffness term
// is then an exact quadratic potential, so damping never adds energy). Newton uses per-stencil
// PSD-projected Hessians, a backtracking (Armijo) line search, and stops when the Newton step is
// below `newton_tolerance` (times the model's size for positions, in radians for angles).
// Linear solves: CHOLMOD supernodal LLT / SimplicialLDLT / CG (linear_solver.hpp), with the pattern
// and symbolic factorisation reused across iterations and steps; optionally inexact (PCG with an
// older factor, or with the factor of a sparsified Hessian), in which case a step that would meet
// the criterion is re-solved accurately first (a truncated CG step is too short to judge by).
//
// After each accepted step: rod reference frames are parallel transported in time, then every
// energy term's end_step hook runs (reference-twist anchors, connections' incremental angles).
// A failed step (no convergence within max_newton_iterations, NaN, a stencil that stays
// inadmissible) keeps the last good state and throws step_error, unless adaptive step halving is on.
//
// State across steps (what a checkpoint carries, integrate/checkpoint.hpp): q_n, v_n, the time, the
// accepted step count, the projection memory's counter (steps since a solve needed projection) and
// the hard constraints' multipliers (the warm start of the next constrained solve): IntegratorState,
// read by saved_state() and set by restore_state(); the model's frames and terms carry their own
// (ElasticModel::save_state), the contact stage its own (ContactStage::save_state). A cached numeric
// factor (reuse_factorization, whose reused-factor CG starts from it) cannot be saved:
// restore_state() drops it, and a run that writes a checkpoint drops its own at that point too
// (drop_factorizations()), so that both continue with the same arithmetic. Everything else the
// integrator keeps (the pattern and its symbolic analysis, K_n, reports) is rebuilt identically from
// the model and the fixed DOFs.
#include <anydim/contact/stage.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/core/timer.hpp>
#include <anydim/core/vec.hpp>
#include <anydim/elastic/energy_concepts.hpp>
#include <anydim/integrate/constraints.hpp>
#include <anydim/integrate/detail/assembly.hpp>
#include <anydim/integrate/linear_solver.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace anydim {

/// A ground plane {x : normal . x = offset} with a simple contact response (full collision handling
/// after Bridson et al. 2002 comes later).
struct GroundPlane {
  enum class Response {
    penalty,   // E = 1/2 k m_v d^2 per vertex at depth d (inside Newton; k in 1/s^2)
    projection // after the step: move vertices onto the plane, remove the inward velocity
  };
  Vec3 normal = Vec3::UnitZ();
  double offset = 0.0;
  Response response = Response::penalty;
  double stiffness = 1e4;
  double friction = 0.0; // projection: tangential speed reduced by friction * |normal speed removed|
};

/// First Newton iterate of a step: dx = 0 (`previous`, the thesis's), dx = h v_n (`velocity`) or
/// dx = h v_n + h^2 M^-1 f_ext (`inertial`, the minimiser of the inertia + external terms). A
/// predictor that is not admissible or has a higher incremental potential than dx = 0 is dropped.
enum class InitialGuess { previous, velocity, inertial };

struct IntegratorOptions {
  double dt = 1.0 / 24.0;
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);
  double mass_damping = 0.0;      // alpha: damping force -alpha M v
  double stiffness_damping = 0.0; // beta: damping force -beta K v
  int max_newton_iterations = 50;
  double newton_tolerance = 1e-6; // max |Newton step| <= tol * model size (positions), <= tol (angles)
  HessianProjection projection = HessianProjection::clamp;
  // Try the exact (unprojected) Hessian first and project only once it is found not positive
  // definite (factorisation fails or the direction is not a descent direction); then projection
  // stays on for the rest of that solve. Keeps Newton quadratic near a solution in compression.
  bool exact_hessian_first = true;
  // With exact_hessian_first: a step that needed projection makes the next steps start projected
  // (each probe of the exact Hessian of an indefinite problem costs a failed factorisation); the
  // exact Hessian is tried again every `projection_memory` steps. 0: probe at every step.
  int projection_memory = 8;
  // With exact_hessian_first: while a solve is projected, try the exact Hessian again every
  // `exact_hessian_retry` iterations (project on demand per iteration rather than per solve:
  // Longva, Loeschner, Fernandez-Fernandez and Bender 2023, "Pitfalls of Projection: A study of
  // Newton-type solvers for incremental potentials"). Per-stencil projection of compressed elements
  // (a cloth buckling after the contact stage's impulses) perturbs the Hessian at the solution too,
  // so a solve that stays projected converges linearly where the exact Hessian, positive definite
  // near the solution, converges quadratically: bench_contact --quick needs 28.4 Newton iterations
  // per frame without retry, 16.3 with 1 (each failed retry costs an assembly and a factorisation;
  // doubling the wait after a failure gave 19.6: docs/contact.md). 0: projection stays on for the
  // rest of the solve (the behaviour the projection memory was tuned with).
  int exact_hessian_retry = 0;
  InitialGuess initial_guess = InitialGuess::previous;
  // Inexact Newton with factorisation reuse (direct solvers only): each Newton system is solved by
  // CG preconditioned with the last numeric factorisation (from an earlier iteration or step, same
  // pattern) to relative residual `reuse_tolerance`; when that fails (not PD, or more than
  // `reuse_max_iterations` iterations) the matrix is factorised afresh. The converged state obeys
  // the same Newton step criterion; only the path to it changes.
  // Defaults measured on bench_elastic's umbrella-sized shell (4 frames, tolerance 1e-5): forcing
  // term 1e-1 needs as many Newton iterations as 1e-2 with fewer CG iterations; a cap of 10 CG
  // iterations beat 6, 20 and 40 (one factorisation costs about 30 preconditioned iterations there).
  bool reuse_factorization = false;
  double reuse_tolerance = 1e-1;
  int reuse_max_iterations = 10;
  // Give a reused-factor solve up as soon as its mean residual reduction per iteration (from the
  // third on) cannot reach reuse_tolerance within reuse_max_iterations (SymmetricSolver::
  // solve_preconditioned): the factorisation it ends in comes earlier, without the wasted iterations.
  bool reuse_early_exit = true;
  // Sparsified preconditioner (direct solvers; models with weak_couplings() terms: shells with hinge
  // bending). Each Newton system A p = -r is first solved by CG preconditioned with a factorisation
  // of the narrow matrix P >= A (A without a hinge's wing-wing couplings, compensated to stay PSD:
  // integrate/detail/assembly.hpp) to relative residual `reuse_tolerance` within
  // `sparsified_max_iterations`; only when that fails is A itself factorised (A's symbolic analysis
  // then waits for that first fallback). With reuse_factorization the last factor of P is tried
  // first (reuse_max_iterations) and P is refactorised only when that fails. Off by default: P's
  // factor is far cheaper (umbrella-sized shell: 77 instead of 297 Mflop, 7.0 instead of 16.4 ms),
  // but the CG on A needs more iterations (67 instead of 45 per frame, Newton 11.4 instead of 10.1)
  // and the per-frame time came out equal within this machine's noise; on a 4x finer shell (12.5 k
  // vertices) it was 35 % slower (645 instead of 135 CG iterations over 3 frames).
  bool sparsified_preconditioner = false;
  int sparsified_max_iterations = 20;
  // An inexact step (reused-factor or sparsified PCG, relative residual reuse_tolerance) may end the
  // Newton solve only after it is re-solved, warm-started, to this relative residual: a truncated CG
  // step is shorter than the Newton step (CG iterates grow in norm), so the loose step would stop
  // Newton early by the step criterion. The re-solve may take 4 * sparsified_max_iterations CG
  // iterations; if it falls short, Newton does not stop on that step. 0: no re-solve.
  double inexact_final_tolerance = 1e-4;
  LinearSolverKind linear_solver = LinearSolverKind::cholmod;
  double cg_tolerance = 1e-8;
  int cg_max_iterations = 20000;
  bool adaptive_step_halving = false;
  int max_halvings = 6;
  double armijo = 1e-4;
  int max_line_search = 40;
  double constraint_tolerance = 1e-10; // constrained solves: converged when max |C| <= this as well
  std::optional<GroundPlane> ground;
};

struct NewtonReport {
  int iterations = 0;
  bool converged = false;
  std::vector<double> residuals;  // ||grad Phi|| over the free DOFs at each iterate
  std::vector<double> step_norms; // max |Newton step| at each iterate
  int line_search_backtracks = 0;
  long linear_iterations = 0;        // CG iterations (1 per direct solve)
  int factorizations = 0;            // numeric factorisations (direct solvers; failed ones included)
  int sparsified_factorizations = 0; // factorisations of the sparsified preconditioner P
  int reused_solves = 0;             // Newton systems solved by CG preconditioned with an older factor
  int regularisations = 0;           // factorisations that needed a diagonal shift or projection
  double assembly_seconds = 0.0;
  double linear_seconds = 0.0; // factorisation + solve
  double seconds = 0.0;
  double constraint_norm = 0.0; // max |C| at the last iterate (constrained solves only)
};

struct StepReport {
  NewtonReport newton; // accumulated over substeps
  int substeps = 0;
  contact::ContactReport contact; // accumulated over substeps (empty without set_contact)
  double contact_seconds = 0.0;   // time in the contact stage, all substeps
};

/// The integrator's state that crosses steps (see the header comment).
struct IntegratorState {
  Eigen::VectorXd q, v;              // DOFs and velocities at the last accepted step
  double time = 0.0;                 // t_n
  std::int64_t steps = 0;            // accepted step() calls
  std::int64_t since_projection = 0; // Newton solves since one needed projection (projection_memory)
  Eigen::VectorXd multipliers;       // lambda of the last constrained solve (empty before the first)
};

template <class Model>
class ImplicitEuler {
public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  explicit ImplicitEuler(Model& model, IntegratorOptions options = {});

  // --- state ---------------------------------------------------------------------------------------
  [[nodiscard]] const Eigen::VectorXd& dofs() const { return q_; }
  [[nodiscard]] const Eigen::VectorXd& velocity() const { return v_; }
  [[nodiscard]] double time() const { return t_; }
  [[nodiscard]] Vec3 position(int v) const { return q_.segment<3>(3 * v); }
  [[nodiscard]] Model& model() { return *model_; }
  [[nodiscard]] const Model& model() const { return *model_; }
  /// Accepted step() calls so far (substeps of a halved step count once).
  [[nodiscard]] std::int64_t steps() const { return steps_; }
  [[nodiscard]] IntegratorOptions& options() { return options_; }
  [[nodiscard]] const IntegratorOptions& options() const { return options_; }
  [[nodiscard]] StageTimer& timer() { return timer_; }
  [[nodiscard]] const SymmetricSolver& solver() const { return solver_; }
  [[nodiscard]] double model_size() const { return size_; }
  [[nodiscard]] int free_dof_count() const { return static_cast<int>(free_.size()); }
  /// The report of the last Newton solve (also after a failure).
  [[nodiscard]] const NewtonReport& last_newton() const { return last_; }

  void set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    if (q.size() != q_.size() || v.size() != v_.size())
      raise<input_error>("ImplicitEuler::set_state: wrong sizes");
    if (!q.allFinite() || !v.allFinite()) raise<input_error>("ImplicitEuler::set_state: state is not finite");
    q_ = q;
    v_ = v;
  }
  void set_velocity(const Eigen::VectorXd& v) { set_state(q_, v); }

  // --- checkpoints (integrate/checkpoint.hpp) -------------------------------------------------------
  /// The state that crosses steps (header comment).
  [[nodiscard]] IntegratorState saved_state() const {
    return {q_, v_, t_, steps_, static_cast<std::int64_t>(steps_since_projection_), multipliers_};
  }
  /// Sets what saved_state() returned (of an integrator on the same model, fixed DOFs and
  /// constraints) and drops the cached factors: the next step computes bit for bit what the saving
  /// integrator's next step computed after drop_factorizations(). input_error on wrong sizes, a
  /// non-finite state or multipliers that do not fit the constraints.
  void restore_state(const IntegratorState& s) {
    if (s.q.size() != q_.size() || s.v.size() != v_.size())
      raise<input_error>("ImplicitEuler::restore_state: ", s.q.size(), " DOFs and ", s.v.size(),
                         " velocities for a model of ", q_.size());
    if (!s.q.allFinite() || !s.v.allFinite())
      raise<input_error>("ImplicitEuler::restore_state: state is not finite");
    if (!std::isfinite(s.time)) raise<input_error>("ImplicitEuler::restore_state: time is not finite");
    if (s.steps < 0 || s.since_projection < 0)
      raise<input_error>("ImplicitEuler::restore_state: negative step counts (", s.steps, ", ",
                         s.since_projection, ")");
    const Eigen::Index rows = constraints_ ? constraints_->rows() : 0;
    if (s.multipliers.size() != 0 && s.multipliers.size() != rows)
      raise<input_error>("ImplicitEuler::restore_state: ", s.multipliers.size(), " multipliers for ", rows,
                         " constraint rows");
    if (!s.multipliers.allFinite())
      raise<input_error>("ImplicitEuler::restore_state: multipliers are not finite");
    q_ = s.q;
    v_ = s.v;
    t_ = s.time;
    steps_ = s.steps;
    steps_since_projection_ =
        static_cast<int>(std::min<std::int64_t>(s.since_projection, std::numeric_limits<int>::max()));
    multipliers_ = s.multipliers;
    drop_factorizations();
  }
  /// Forgets the cached numeric factors (A's and the sparsified preconditioner's; the analyses stay):
  /// with reuse_factorization the next Newton system is factorised afresh, as after restore_state().
  void drop_factorizations() {
    solver_.drop_factor();
    narrow_solver_.drop_factor();
  }

  // --- boundary conditions ---------------------------------------------------------------------------
  /// Fixes vertex v at its current position.
  void pin_vertex(int v) {
    check_vertex(v);
    for (int c = 0; c < 3; ++c)
      fix(3 * v + c, {});
  }
  /// Fixes the material angle of rod edge e at its current value.
  void pin_angle(int e) {
    check_angle(e);
    fix(model_->layout().angle(e), {});
  }
  /// Scripted (kinematic) vertex: its position at time t is x(t).
  void script_vertex(int v, std::function<Vec3(double)> x) {
    check_vertex(v);
    auto shared = std::make_shared<std::function<Vec3(double)>>(std::move(x));
    for (int c = 0; c < 3; ++c)
      fix(3 * v + c, [shared, c](double t) { return (*shared)(t)[c]; });
  }
  /// Scripted material angle of rod edge e (e.g. a prescribed rotation theta(t) = omega t).
  void script_angle(int e, std::function<double(double)> theta) {
    check_angle(e);
    fix(model_->layout().angle(e), std::move(theta));
  }
  /// Frees a pinned or scripted DOF.
  void release_dof(int d) {
    if (fixed_[static_cast<std::size_t>(d)]) {
      fixed_[static_cast<std::size_t>(d)] = 0;
      scripts_[static_cast<std::size_t>(d)] = {};
      pattern_dirty_ = true;
    }
  }
  void release_vertex(int v) {
    for (int c = 0; c < 3; ++c)
      release_dof(3 * v + c);
  }
  [[nodiscard]] bool is_fixed(int d) const { return fixed_[static_cast<std::size_t>(d)] != 0; }
  /// Constant external force per DOF (added to gravity; torque for angle DOFs).
  void set_external_force(const Eigen::VectorXd& f) {
    if (f.size() != q_.size() || !f.allFinite())
      raise<input_error>("ImplicitEuler::set_external_force: bad vector");
    external_ = f;
  }

  // --- equality constraints (hard connections) ------------------------------------------------------
  /// Imposes C(x) = 0 in every Newton solve (step and solve_static): each iterate solves the KKT system
  ///   [ A   J^T ] [ p  ]   [ -(grad Phi + J^T lambda) ]
  ///   [ J   0   ] [ dl ] = [ -C                       ]
  /// over the free DOFs (A: the incremental potential's Hessian as in the unconstrained solve, plus
  /// sum_k lambda_k Hess C_k) by sparse LU (the KKT matrix is symmetric indefinite), with a backtracking
  /// line search on the l1 exact-penalty merit Phi + mu |C|_1 (mu >= 2 |lambda|_inf; Nocedal & Wright,
  /// §18.3). The multipliers are warm-started from the last step. nullptr removes the constraints.
  void set_constraints(std::shared_ptr<const EqualityConstraints> c) {
    constraints_ = std::move(c);
    multipliers_.resize(0);
  }
  // --- collision response ----------------------------------------------------------------------------
  /// Runs `stage` on every accepted Newton solution (contact/stage.hpp; contact::make_contact builds the
  /// Bridson et al. 2002 response): with x the solution and v = (x - q_n) / h, the stage changes the
  /// velocities of the free position DOFs, then x = q_n + h v for those DOFs (angle DOFs keep Newton's
  /// value; rod frames are transported from the new positions as usual). Before the ground projection.
  /// nullptr removes it.
  void set_contact(std::shared_ptr<contact::ContactStage> stage) { contact_ = std::move(stage); }
  [[nodiscard]] const std::shared_ptr<contact::ContactStage>& contact_stage() const { return contact_; }

  /// Multipliers lambda of the last constrained solve (constraint forces -J^T lambda).
  [[nodiscard]] const Eigen::VectorXd& multipliers() const { return multipliers_; }

  // --- energies --------------------------------------------------------------------------------------
  [[nodiscard]] double kinetic_energy() const { return 0.5 * v_.dot(model_->mass().cwiseProduct(v_)); }
  [[nodiscard]] double elastic_energy() const;
  /// Elastic + gravity + external-force + contact potential at the current state.
  [[nodiscard]] double potential_energy() const;

  // --- stepping --------------------------------------------------------------------------------------
  /// Advances by options().dt. Throws step_error (state unchanged) on failure unless adaptive halving
  /// is on, in which case the step is split recursively up to max_halvings times (on final failure
  /// the state is the last accepted substep).
  StepReport step();

  /// Newton on E(x) - f_ext . x with the fixed DOFs at their values at the current time (a static
  /// equilibrium; inertia and damping off). Frames and hooks are updated as after a step. Throws
  /// solver_error (state unchanged) on failure.
  NewtonReport solve_static(int max_iterations = 200);

private:
  void check_options() const {
    if (!(options_.dt > 0.0) || !std::isfinite(options_.dt))
      raise<input_error>("ImplicitEuler: dt must be > 0 (got ", options_.dt, ")");
    if (options_.mass_damping < 0.0 || options_.stiffness_damping < 0.0)
      raise<input_error>("ImplicitEuler: Rayleigh damping coefficients must be >= 0");
    if (!options_.gravity.allFinite()) raise<input_error>("ImplicitEuler: gravity is not finite");
    if (options_.max_newton_iterations < 1)
      raise<input_error>("ImplicitEuler: max_newton_iterations must be >= 1");
    if (options_.exact_hessian_retry < 0)
      raise<input_error>("ImplicitEuler: exact_hessian_retry must be >= 0");
    if (options_.ground && !(options_.ground->normal.norm() > 0.0))
      raise<input_error>("ImplicitEuler: ground normal is zero");
  }
  void check_vertex(int v) const {
    if (v < 0 || v >= model_->layout().vertices)
      raise<input_error>("ImplicitEuler: vertex ", v, " out of range");
  }
  void check_angle(int e) const {
    if (e < 0 || e >= model_->layout().angles)
      raise<input_error>("ImplicitEuler: rod edge ", e, " out of range (", model_->layout().angles,
                         " angle DOFs)");
  }
  void fix(int d, std::function<double(double)> script) {
    if (!fixed_[static_cast<std::size_t>(d)]) pattern_dirty_ = true;
    fixed_[static_cast<std::size_t>(d)] = 1;
    scripts_[static_cast<std::size_t>(d)] = std::move(script);
  }
  void apply_scripts(Eigen::VectorXd& x, double t) const {
    for (std::size_t d = 0; d < fixed_.size(); ++d)
      if (fixed_[d] && scripts_[d]) x[static_cast<Eigen::Index>(d)] = scripts_[d](t);
  }

  Eigen::VectorXd external_force_vector() const {
    Eigen::VectorXd f = external_;
    const auto& m = model_->mass();
    for (int v = 0; v < model_->layout().vertices; ++v)
      for (int c = 0; c < 3; ++c)
        f[3 * v + c] += m[3 * v + c] * options_.gravity[c];
    return f;
  }

  /// Penalty ground energy (and its gradient / Hessian slots when asked).
  double contact_energy(const Eigen::VectorXd& x, Eigen::VectorXd* grad, double* values) const {
    if (!options_.ground || options_.ground->response != GroundPlane::Response::penalty) return 0.0;
    const GroundPlane& g = *options_.ground;
    const Vec3 n = g.normal.normalized();
    const double off = g.offset / g.normal.norm();
    double e = 0.0;
    const auto& m = model_->mass();
    for (int v = 0; v < model_->layout().vertices; ++v) {
      const double d = n.dot(x.segment<3>(3 * v)) - off;
      if (d >= 0.0) continue;
      const double k = g.stiffness * m[3 * v];
      e += 0.5 * k * d * d;
      if (grad) grad->segment<3>(3 * v) += k * d * n;
      if (values)
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b <= a; ++b) {
            const int s = assembler_.vertex_block(v, a, b);
            if (s >= 0) values[s] += k * n[a] * n[b];
          }
    }
    return e;
  }

  void prepare_pattern() {
    if (!pattern_dirty_ && assembler_.built() &&
        assembler_.narrow_requested() == options_.sparsified_preconditioner)
      return;
    auto scope = timer_.scope("pattern + symbolic");
    const int n = model_->layout().size();
    std::vector<int> free_index(static_cast<std::size_t>(n), -1);
    free_.clear();
    for (int d = 0; d < n; ++d)
      if (!fixed_[static_cast<std::size_t>(d)]) {
        free_index[static_cast<std::size_t>(d)] = static_cast<int>(free_.size());
        free_.push_back(d);
      }
    assembler_.build(*model_, free_index, static_cast<int>(free_.size()), options_.sparsified_preconditioner);
    kn_ = assembler_.matrix();
    // With the sparsified preconditioner A itself is factorised only as a fallback: its symbolic
    // analysis then waits for the first factorisation (SymmetricSolver::factorize analyses lazily).
    solver_.invalidate();
    if (!free_.empty() && !sparsified_active()) solver_.analyze(assembler_.matrix());
    narrow_solver_ = SymmetricSolver(options_.linear_solver); // analysed at its first factorisation
    pattern_dirty_ = false;
  }

  void advance(double h, int depth, StepReport& rep) {
    std::string why;
    if (try_step(h, rep, why)) return;
    if (!options_.adaptive_step_halving || depth >= options_.max_halvings)
      raise<step_error>("ImplicitEuler: step at t = ", t_, " with dt = ", h, " failed: ", why,
                        options_.adaptive_step_halving ? " (after step halving)" : "",
                        "; state kept at t = ", t_);
    advance(0.5 * h, depth + 1, rep);
    advance(0.5 * h, depth + 1, rep);
  }

  bool try_step(double h, StepReport& rep, std::string& why) {
    prepare_pattern();
    Eigen::VectorXd x = q_;
    apply_scripts(x, t_ + h);
    if (options_.stiffness_damping > 0.0 && !free_.empty()) {
      // K_n: projected elastic Hessian at the start of the step (Rayleigh stiffness damping)
      auto scope = timer_.scope("assemble");
      std::fill(kn_.valuePtr(), kn_.valuePtr() + kn_.nonZeros(), 0.0);
      Eigen::VectorXd g = Eigen::VectorXd::Zero(q_.size());
      typename detail::Assembler<Model>::Failure f;
      assembler_.assemble(*model_, q_, EvalRequest{EvalOrder::hessian, HessianProjection::clamp}, g,
                          kn_.valuePtr(), f);
      if (!f.ok) {
        why = "start state not admissible";
        return false;
      }
    }
    NewtonReport& nr = last_;
    nr = NewtonReport{};
    predict(h, x, nr);
    const bool ok = newton(h, x, q_, v_, options_.max_newton_iterations, nr, why);
    accumulate(rep.newton, nr);
    if (!ok) return false;
    Eigen::VectorXd v = (x - q_) / h;
    if (contact_) {
      auto scope = timer_.scope("contact");
      const double t0 = seconds_now();
      rep.contact.accumulate(contact_->apply(q_, v, fixed_, h));
      for (int d = 0; d < 3 * model_->layout().vertices; ++d)
        if (!fixed_[static_cast<std::size_t>(d)]) x[d] = q_[d] + h * v[d];
      rep.contact_seconds += seconds_now() - t0;
    }
    if (options_.ground && options_.ground->response == GroundPlane::Response::projection)
      project_contacts(x, v);
    q_ = x;
    v_ = v;
    t_ += h;
    ++rep.substeps;
    finish_step();
    return true;
  }

  /// Replaces x (= x_n with scripted DOFs at t + h) by the predictor of options().initial_guess
  /// when that is admissible and lowers the incremental potential.
  void predict(double h, Eigen::VectorXd& x, NewtonReport& rep) {
    if (options_.initial_guess == InitialGuess::previous || free_.empty()) return;
    const Eigen::VectorXd fext = external_force_vector();
    Eigen::VectorXd xp = x;
    const auto& m = model_->mass();
    for (int d : free_) {
      xp[d] += h * v_[d];
      if (options_.initial_guess == InitialGuess::inertial && m[d] > 0.0) xp[d] += h * h * fext[d] / m[d];
    }
    double phi0 = 0.0, phip = 0.0;
    if (!potential(h, x, q_, v_, fext, options_.projection, false, phi0, nullptr, rep)) return;
    if (potential(h, xp, q_, v_, fext, options_.projection, false, phip, nullptr, rep) && phip < phi0) x = xp;
  }

  void finish_step() {
    auto scope = timer_.scope("frames + hooks");
    model_->end_step(q_);
  }

  void project_contacts(Eigen::VectorXd& x, Eigen::VectorXd& v) const {
    const GroundPlane& g = *options_.ground;
    const Vec3 n = g.normal.normalized();
    const double off = g.offset / g.normal.norm();
    for (int i = 0; i < model_->layout().vertices; ++i) {
      if (fixed_[static_cast<std::size_t>(3 * i)]) continue;
      const double d = n.dot(x.segment<3>(3 * i)) - off;
      if (d >= 0.0) continue;
      x.segment<3>(3 * i) -= d * n;
      const double vn = n.dot(v.segment<3>(3 * i));
      if (vn < 0.0) {
        Vec3 vt = v.segment<3>(3 * i) - vn * n;
        const double st = vt.norm();
        if (st > 0.0) vt *= std::max(0.0, 1.0 - g.friction * (-vn) / st);
        v.segment<3>(3 * i) = vt;
      }
    }
  }

  static void accumulate(NewtonReport& a, const NewtonReport& b) {
    a.iterations += b.iterations;
    a.converged = b.converged;
    a.residuals.insert(a.residuals.end(), b.residuals.begin(), b.residuals.end());
    a.step_norms.insert(a.step_norms.end(), b.step_norms.begin(), b.step_norms.end());
    a.line_search_backtracks += b.line_search_backtracks;
    a.linear_iterations += b.linear_iterations;
    a.regularisations += b.regularisations;
    a.factorizations += b.factorizations;
    a.sparsified_factorizations += b.sparsified_factorizations;
    a.reused_solves += b.reused_solves;
    a.assembly_seconds += b.assembly_seconds;
    a.linear_seconds += b.linear_seconds;
    a.seconds += b.seconds;
  }

  /// Incremental potential at x (h > 0) or the static potential (h == 0); optionally its free
  /// gradient and Hessian (into the assembler's matrix). False when a stencil is inadmissible.
  bool potential(double h, const Eigen::VectorXd& x, const Eigen::VectorXd& xn, const Eigen::VectorXd& vn,
                 const Eigen::VectorXd& fext, HessianProjection projection, bool derivatives, double& phi,
                 Eigen::VectorXd* rf, NewtonReport& rep) {
    typename detail::Assembler<Model>::Failure f;
    const double t0 = seconds_now();
    Matrix& A = assembler_.matrix();
    double e = 0.0;
    Eigen::VectorXd g;
    if (derivatives) {
      std::fill(A.valuePtr(), A.valuePtr() + A.nonZeros(), 0.0);
      g = Eigen::VectorXd::Zero(x.size());
      e = assembler_.assemble(*model_, x, EvalRequest{EvalOrder::hessian, projection}, g, A.valuePtr(), f);
      if (f.ok) e += contact_energy(x, &g, A.valuePtr());
    } else {
      e = assembler_.energy(*model_, x, f);
      if (f.ok) e += contact_energy(x, nullptr, nullptr);
    }
    rep.assembly_seconds += seconds_now() - t0;
    if (!f.ok || !std::isfinite(e)) return false;
    phi = e;
    const auto& m = model_->mass();
    const bool dyn = h > 0.0;
    const double alpha = options_.mass_damping, beta = options_.stiffness_damping;
    Eigen::VectorXd dxf;
    if (dyn && beta > 0.0) {
      dxf.resize(static_cast<Eigen::Index>(free_.size()));
      for (std::size_t i = 0; i < free_.size(); ++i)
        dxf[static_cast<Eigen::Index>(i)] = x[free_[i]] - xn[free_[i]];
    }
    for (std::size_t i = 0; i < free_.size(); ++i) {
      const int d = free_[i];
      phi -= fext[d] * x[d];
      if (dyn) {
        const double dx = x[d] - xn[d], r = dx - h * vn[d];
        phi += 0.5 * m[d] * (r * r / (h * h) + alpha * dx * dx / h);
      }
    }
    Eigen::VectorXd kdx;
    if (dyn && beta > 0.0) {
      kdx = kn_.selfadjointView<Eigen::Lower>() * dxf;
      phi += 0.5 * beta / h * dxf.dot(kdx);
    }
    if (!std::isfinite(phi)) return false;
    if (!derivatives) return true;
    rf->resize(static_cast<Eigen::Index>(free_.size()));
    double* vals = A.valuePtr();
    for (std::size_t i = 0; i < free_.size(); ++i) {
      const int d = free_[i];
      double r = g[d] - fext[d];
      if (dyn) {
        const double dx = x[d] - xn[d];
        r += m[d] * ((dx - h * vn[d]) / (h * h) + alpha * dx / h);
        vals[assembler_.diagonal(static_cast<int>(i))] += m[d] * (1.0 / (h * h) + alpha / h);
      }
      (*rf)[static_cast<Eigen::Index>(i)] = r;
    }
    if (dyn && beta > 0.0) {
      *rf += (beta / h) * kdx;
      const double* kv = kn_.valuePtr();
      for (Eigen::Index s = 0; s < A.nonZeros(); ++s)
        vals[s] += (beta / h) * kv[s];
    }
    return rf->allFinite();
  }

  bool newton(double h, Eigen::VectorXd& x, const Eigen::VectorXd& xn, const Eigen::VectorXd& vn,
              int max_iterations, NewtonReport& rep, std::string& why) {
    const double t_start = seconds_now();
    auto total = timer_.scope("newton");
    const Eigen::VectorXd fext = external_force_vector();
    if (free_.empty()) {
      double phi = 0.0;
      rep.converged = potential(h, x, xn, vn, fext, options_.projection, false, phi, nullptr, rep);
      if (!rep.converged) why = "a stencil is not admissible at the scripted configuration";
      return rep.converged;
    }
    if (constraints_) return newton_constrained(h, x, xn, vn, fext, max_iterations, rep, why, t_start);
    const int nf = static_cast<int>(free_.size());
    Eigen::VectorXd r(nf), p = Eigen::VectorXd::Zero(nf), xt;
    Matrix& A = assembler_.matrix();
    HessianProjection proj = options_.exact_hessian_first ? HessianProjection::none : options_.projection;
    if (proj == HessianProjection::none && steps_since_projection_ < options_.projection_memory)
      proj = options_.projection;
    ++steps_since_projection_;
    const long factorizations_before = solver_.factorizations();
    struct CountFactorizations { // also on the early returns
      NewtonReport& rep;
      const SymmetricSolver& solver;
      long before;
      ~CountFactorizations() { rep.factorizations += static_cast<int>(solver.factorizations() - before); }
    } count_factorizations{rep, solver_, factorizations_before};
    int since_projection = 0; // exact_hessian_retry: iterations since the last projection
    for (int it = 0; it < max_iterations; ++it) {
      double phi = 0.0;
      if (options_.exact_hessian_retry > 0 && options_.exact_hessian_first && it > 0 &&
          proj != HessianProjection::none && ++since_projection >= options_.exact_hessian_retry)
        proj = HessianProjection::none; // try the exact Hessian again (project_stencils if not PD)
      if (!potential(h, x, xn, vn, fext, proj, true, phi, &r, rep)) {
        why = it == 0 ? "the start configuration is not admissible (inverted or degenerate element, NaN)"
                      : "NaN or inadmissible stencil during Newton";
        return false;
      }
      rep.residuals.push_back(r.norm());
      if (r.lpNorm<Eigen::Infinity>() == 0.0) { // exactly stationary (e.g. a linear problem after one step)
        rep.step_norms.push_back(0.0);
        rep.iterations = it + 1;
        rep.converged = true;
        rep.seconds = seconds_now() - t_start;
        return true;
      }
      // solve A p = -r; on a non-PD matrix project (if not yet) then shift the diagonal
      double shift = 0.0;
      bool solved = false;
      SymmetricSolver* inexact = nullptr; // the preconditioner of an inexact (PCG) step
      // the exact Hessian is not PD here: reassemble with projected stencils (kept for this solve)
      auto project_stencils = [&] {
        proj = options_.projection;
        steps_since_projection_ = 0;
        since_projection = 0;
        if (potential(h, x, xn, vn, fext, proj, true, phi, &r, rep)) return true;
        why = "NaN or inadmissible stencil during Newton";
        return false;
      };
      const bool sparsified = sparsified_active();
      bool try_sparsified = sparsified;
      // factorisation reuse: CG preconditioned with the last factor (of P when sparsified, else of A)
      if (SymmetricSolver& old = sparsified ? narrow_solver_ : solver_;
          options_.reuse_factorization && old.has_factor()) {
        const double t0 = seconds_now();
        auto s = timer_.scope("reused-factor CG");
        solved = old.solve_preconditioned(A, -r, p, options_.reuse_tolerance, options_.reuse_max_iterations,
                                          options_.reuse_early_exit) &&
                 r.dot(p) < 0.0;
        rep.linear_iterations += old.iterations();
        rep.linear_seconds += seconds_now() - t0;
        if (solved) {
          ++rep.reused_solves;
          inexact = &old;
        }
      }
      for (int attempt = 0; attempt < 12 && !solved; ++attempt) {
        if (try_sparsified) { // one try per matrix: factorise P, CG on A; else A's own factorisation
          try_sparsified = false;
          const double t0 = seconds_now();
          bool pd;
          {
            {
              auto s = timer_.scope("sparsified factor");
              assembler_.narrow_values(A.valuePtr());
              // Rayleigh stiffness damping (beta/h) K_n is in A's values; its dropped entries get
              // the scalar diagonal compensation (|a| on both diagonals: PSD-safe as well)
              if (h > 0.0 && options_.stiffness_damping > 0.0)
                assembler_.compensate_dropped(kn_.valuePtr(), options_.stiffness_damping / h);
              pd = narrow_solver_.factorize(assembler_.narrow());
            }
            ++rep.sparsified_factorizations;
            auto s = timer_.scope("sparsified CG");
            if (pd) {
              solved = narrow_solver_.solve_preconditioned(A, -r, p, options_.reuse_tolerance,
                                                           options_.sparsified_max_iterations, false) &&
                       r.dot(p) < 0.0;
              rep.linear_iterations += narrow_solver_.iterations();
            }
          }
          rep.linear_seconds += seconds_now() - t0;
          if (solved) {
            inexact = &narrow_solver_;
            break;
          }
          if (proj == HessianProjection::none && options_.projection != HessianProjection::none) {
            // P's compensation is PSD-safe (P >= A) only for projected stencils: from unprojected
            // ones P may be indefinite or a poor preconditioner, so project and try again before
            // paying for A's own factorisation
            ++rep.regularisations;
            if (!project_stencils()) return false;
            try_sparsified = true;
            continue;
          }
        }
        const double t0 = seconds_now();
        bool fac;
        {
          auto s = timer_.scope("factorize");
          fac = solver_.factorize(A);
        }
        if (fac) {
          auto s = timer_.scope("solve");
          if (!solver_.direct()) p.setZero();
          solved = solver_.solve(-r, p) && r.dot(p) < 0.0;
          rep.linear_iterations += solver_.iterations();
        }
        rep.linear_seconds += seconds_now() - t0;
        if (solved) break;
        ++rep.regularisations;
        if (proj == HessianProjection::none && options_.projection != HessianProjection::none) {
          if (!project_stencils()) return false;
          try_sparsified = sparsified;
          continue;
        }
        double dmax = 0.0;
        for (int i = 0; i < nf; ++i)
          dmax = std::max(dmax, std::abs(A.valuePtr()[assembler_.diagonal(i)]));
        const double add = shift == 0.0 ? 1e-10 * std::max(dmax, 1e-300) : shift * 9.0;
        for (int i = 0; i < nf; ++i)
          A.valuePtr()[assembler_.diagonal(i)] += add;
        shift += add;
      }
      if (!solved) {
        why = "the linear solve failed (matrix not positive definite after regularisation)";
        return false;
      }
      // convergence criterion on the step (an inexact step is first re-solved more accurately)
      double step = step_measure(p);
      if (step <= 1.0 && inexact && options_.inexact_final_tolerance > 0.0) {
        const double t0 = seconds_now();
        auto s = timer_.scope("final re-solve");
        Eigen::VectorXd pr = p;
        const bool ok = inexact->solve_preconditioned(A, -r, pr, options_.inexact_final_tolerance,
                                                      4 * options_.sparsified_max_iterations, false, true) &&
                        r.dot(pr) < 0.0;
        rep.linear_iterations += inexact->iterations();
        rep.linear_seconds += seconds_now() - t0;
        // not reached: keep the loose step but do not stop on it (the next iteration solves again)
        step = ok ? step_measure(pr) : std::max(step_measure(p), 1.0 + 1e-12);
        if (ok) p = pr;
      }
      rep.step_norms.push_back(step * options_.newton_tolerance);
      rep.iterations = it + 1;
      // backtracking line search on Phi
      auto ls = timer_.scope("line search");
      const double slope = r.dot(p);
      double a = 1.0, phit = 0.0;
      bool accepted = false;
      for (int k = 0; k < options_.max_line_search; ++k) {
        xt = x;
        for (int i = 0; i < nf; ++i)
          xt[free_[static_cast<std::size_t>(i)]] += a * p[i];
        if (potential(h, xt, xn, vn, fext, proj, false, phit, nullptr, rep) &&
            (phit <= phi + options_.armijo * a * slope ||
             (step <= 1.0 && phit <= phi + 1e-12 * std::abs(phi)))) {
          accepted = true;
          break;
        }
        a *= 0.5;
        ++rep.line_search_backtracks;
      }
      if (!accepted) {
        if (step <= 1.0) { // the step is below tolerance: round-off stalls the line search
          rep.converged = true;
          rep.seconds = seconds_now() - t_start;
          return true;
        }
        why = "the line search found no decrease (non-descent direction or inadmissible region)";
        return false;
      }
      x = xt;
      if (step <= 1.0) {
        rep.converged = true;
        rep.seconds = seconds_now() - t_start;
        return true;
      }
    }
    why = "Newton did not converge within the allowed iterations";
    rep.seconds = seconds_now() - t_start;
    return false;
  }

  [[nodiscard]] bool sparsified_active() const {
    return options_.sparsified_preconditioner && assembler_.has_narrow() && solver_.direct();
  }

  /// max_i |p_i| / tol_i over the free DOFs (tol: newton_tolerance times the model size for
  /// positions, in radians for angles): the Newton step criterion (<= 1: converged).
  [[nodiscard]] double step_measure(const Eigen::VectorXd& p) const {
    double step = 0.0;
    for (std::size_t i = 0; i < free_.size(); ++i) {
      const double tol = options_.newton_tolerance * (model_->layout().is_angle(free_[i]) ? 1.0 : size_);
      step = std::max(step, std::abs(p[static_cast<Eigen::Index>(i)]) / tol);
    }
    return step;
  }

  /// Newton on the incremental potential with the equality constraints (set_constraints).
  bool newton_constrained(double h, Eigen::VectorXd& x, const Eigen::VectorXd& xn, const Eigen::VectorXd& vn,
                          const Eigen::VectorXd& fext, int max_iterations, NewtonReport& rep,
                          std::string& why, double t_start) {
    const int nf = static_cast<int>(free_.size()), m = constraints_->rows(), n = static_cast<int>(x.size());
    std::vector<int> free_index(static_cast<std::size_t>(n), -1);
    for (int i = 0; i < nf; ++i)
      free_index[static_cast<std::size_t>(free_[static_cast<std::size_t>(i)])] = i;
    if (multipliers_.size() != m) multipliers_ = Eigen::VectorXd::Zero(m);
    Eigen::VectorXd& lambda = multipliers_;
    const Matrix& A = assembler_.matrix();
    Eigen::VectorXd r, C, rt, Ct, xt;
    Eigen::SparseMatrix<double> J, Jt;
    double mu = 0.0, phi = 0.0;
    const HessianProjection proj = options_.projection;
    if (!constraints_->evaluate(x, C, J)) {
      why = "a constraint is not defined at the start configuration";
      return false;
    }
    for (int it = 0; it < max_iterations; ++it) {
      if (!potential(h, x, xn, vn, fext, proj, true, phi, &r, rep)) {
        why = "NaN or inadmissible stencil during constrained Newton";
        return false;
      }
      std::vector<Eigen::Triplet<double>> trip, hc;
      trip.reserve(static_cast<std::size_t>(2 * A.nonZeros() + 2 * J.nonZeros()));
      for (int k = 0; k < A.outerSize(); ++k)
        for (Matrix::InnerIterator e(A, k); e; ++e) {
          trip.emplace_back(static_cast<int>(e.row()), static_cast<int>(e.col()), e.value());
          if (e.row() != e.col())
            trip.emplace_back(static_cast<int>(e.col()), static_cast<int>(e.row()), e.value());
        }
      if (!constraints_->lagrangian_hessian(x, lambda, hc)) {
        why = "a constraint Hessian is not defined during constrained Newton";
        return false;
      }
      detail::append_free_block(hc, free_index, trip);
      detail::append_constraint_jacobian(J, free_index, nf, trip);
      Eigen::SparseMatrix<double> K(nf + m, nf + m);
      K.setFromTriplets(trip.begin(), trip.end());
      K.makeCompressed();
      const Eigen::VectorXd jl = J.transpose() * lambda;
      Eigen::VectorXd rhs(nf + m);
      for (int i = 0; i < nf; ++i)
        rhs[i] = -(r[i] + jl[free_[static_cast<std::size_t>(i)]]);
      rhs.tail(m) = -C;
      rep.residuals.push_back(rhs.norm());
      const double t0 = seconds_now();
      Eigen::VectorXd step;
      bool solved = false;
      {
        auto s = timer_.scope("factorize (KKT)");
        solved = constraints_->solve_kkt(K, rhs, step);
      }
      ++rep.factorizations;
      rep.linear_seconds += seconds_now() - t0;
      ++rep.linear_iterations;
      if (!solved) {
        why = "the KKT matrix is singular (redundant or conflicting constraints?) or its solve is not finite";
        return false;
      }
      const double snorm = step_measure(step.head(nf));
      rep.step_norms.push_back(snorm * options_.newton_tolerance);
      rep.iterations = it + 1;
      // line search on the l1 exact-penalty merit phi + mu |C|_1 (J p = -C: slope r.p - mu |C|_1)
      const Eigen::VectorXd l_new = lambda + step.tail(m);
      if (m > 0) mu = std::max(mu, 2.0 * l_new.lpNorm<Eigen::Infinity>());
      const double c1 = C.lpNorm<1>();
      const double slope = r.dot(step.head(nf)) - mu * c1, merit0 = phi + mu * c1;
      double a = 1.0;
      bool accepted = false;
      auto ls = timer_.scope("line search");
      for (int k = 0; k < options_.max_line_search; ++k) {
        xt = x;
        for (int i = 0; i < nf; ++i)
          xt[free_[static_cast<std::size_t>(i)]] += a * step[i];
        double phit = 0.0;
        if (constraints_->evaluate(xt, Ct, Jt) &&
            potential(h, xt, xn, vn, fext, proj, false, phit, nullptr, rep)) {
          const double merit = phit + mu * Ct.lpNorm<1>();
          if ((slope < 0.0 && merit <= merit0 + options_.armijo * a * slope) ||
              (snorm * a <= 1.0 && merit <= merit0 + 1e-12 * std::abs(merit0))) {
            accepted = true;
            break;
          }
          if (slope >= 0.0 && Ct.norm() < (1.0 - 1e-4 * a) * C.norm() + 1e-300 &&
              phit <= phi + 1e-9 * std::abs(phi)) {
            accepted = true;
            break;
          }
        }
        a *= 0.5;
        ++rep.line_search_backtracks;
      }
      if (!accepted) {
        rep.constraint_norm = m > 0 ? C.lpNorm<Eigen::Infinity>() : 0.0;
        if (snorm <= 1.0 && rep.constraint_norm <= options_.constraint_tolerance) {
          rep.converged = true;
          rep.seconds = seconds_now() - t_start;
          return true;
        }
        why = "the constrained line search found no decrease of the merit function";
        return false;
      }
      x = xt;
      C = Ct;
      J = Jt;
      lambda += a * step.tail(m);
      rep.constraint_norm = m > 0 ? C.lpNorm<Eigen::Infinity>() : 0.0;
      if (snorm * a <= 1.0 && rep.constraint_norm <= options_.constraint_tolerance) {
        rep.converged = true;
        rep.seconds = seconds_now() - t_start;
        return true;
      }
    }
    why = "constrained Newton did not converge within the allowed iterations (|C| = " +
          std::to_string(C.size() > 0 ? C.lpNorm<Eigen::Infinity>() : 0.0) + ")";
    rep.seconds = seconds_now() - t_start;
    return false;
  }

  Model* model_;
  IntegratorOptions options_;
  Eigen::VectorXd q_, v_, external_;
  double t_ = 0.0;
  std::int64_t steps_ = 0;
  double size_ = 1.0;
  std::vector<char> fixed_;
  std::vector<std::function<double(double)>> scripts_;
  std::vector<int> free_;
  bool pattern_dirty_ = true;
  int steps_since_projection_ =
      std::numeric_limits<int>::max() / 2; // Newton solves since one needed projection
  detail::Assembler<Model> assembler_;
  Matrix kn_;
  SymmetricSolver solver_;
  SymmetricSolver narrow_solver_; // factorises the sparsified preconditioner (assembler_.narrow())
  StageTimer timer_;
  NewtonReport last_;
  std::shared_ptr<const EqualityConstraints> constraints_; // hard constraints (none: unconstrained path)
  std::shared_ptr<contact::ContactStage> contact_;         // collision response (none: not run)
  Eigen::VectorXd multipliers_;
};

// The entry points are defined out of the class (not implicitly inline), so an explicit
// instantiation declaration (anydim/precompiled/elastic.hpp) keeps a TU from instantiating the Newton solver,
// the assembler and every energy term behind them.
template <class Model>
ImplicitEuler<Model>::ImplicitEuler(Model& model, IntegratorOptions options)
    : model_(&model), options_(std::move(options)), q_(model.initial_dofs()),
      v_(Eigen::VectorXd::Zero(model.layout().size())),
      solver_(options_.linear_solver, options_.cg_tolerance, options_.cg_max_iterations) {
  const int n = model.layout().size();
  fixed_.assign(static_cast<std::size_t>(n), 0);
  scripts_.resize(static_cast<std::size_t>(n));
  external_ = Eigen::VectorXd::Zero(n);
  // model size: bounding-box diagonal of the initial positions (scales the Newton tolerance)
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int v = 0; v < model.layout().vertices; ++v) {
    lo = lo.cwiseMin(q_.segment<3>(3 * v));
    hi = hi.cwiseMax(q_.segment<3>(3 * v));
  }
  size_ = model.layout().vertices > 0 ? std::max((hi - lo).norm(), 1e-12) : 1.0;
  check_options();
  (void)model.energy(q_); // raises input_error naming the stencil when the start is not admissible
}
template <class Model>
double ImplicitEuler<Model>::elastic_energy() const {
  return model_->energy(q_);
}
template <class Model>
double ImplicitEuler<Model>::potential_energy() const {
  return model_->energy(q_) - external_force_vector().dot(q_) + contact_energy(q_, nullptr, nullptr);
}
template <class Model>
StepReport ImplicitEuler<Model>::step() {
  check_options();
  StepReport rep;
  advance(options_.dt, 0, rep);
  ++steps_;
  return rep;
}
template <class Model>
NewtonReport ImplicitEuler<Model>::solve_static(int max_iterations) {
  check_options();
  prepare_pattern();
  Eigen::VectorXd x = q_;
  apply_scripts(x, t_);
  NewtonReport& rep = last_;
  rep = NewtonReport{};
  std::string why;
  if (!newton(0.0, x, q_, v_, max_iterations, rep, why))
    raise<solver_error>("ImplicitEuler::solve_static: ", why, " after ", rep.iterations,
                        " Newton iterations");
  q_ = x;
  v_.setZero();
  finish_step();
  return rep;
}

} // namespace anydim
