#pragma once
// SmokeSolver<D>: the MAC-grid smoke solver of thesis Algorithm 1 (§9.1-9.4, ch. 10, §13.3), one
// code path for 2D and 3D. Per step (operator splitting):
//   sources            -- smoke density / temperature sources and particle emitters;
//   forces             -- gravity, buoyancy (density, temperature), user force callbacks (line 2);
//   projection         -- cut-cell pressure projection, eq. 9.5-9.10 (line 3), warm-started;
//   extrapolation      -- face velocities into the solid (free-slip approximation for the direct
//                         interpolant, §11.2), fluxes W u untouched;
//   psi construction   -- whatever the interpolant builder does to build its field (Curl-Flow:
//                         sweeping, boundary fix, gauge; lines 4-5); skipped for direct interpolation;
//   particle advection -- passive particles through the built VelocityField with CFL substepping,
//                         collision policy and wall removal (lines 6 / 8): the solver never knows
//                         which interpolant it is;
//   scalar advection   -- density and temperature, semi-Lagrangian RK3 (or MacCormack);
//   velocity advection -- semi-Lagrangian RK3 with multilinear interpolation (line 10), or MacCormack.
// Every stage is timed in timer() (anydim::StageTimer); a stage with nothing to do is recorded as
// skipped (no sources, no forces, no solid, no particles, ...). Solver iterations are attributed to
// "projection".
//
// Solids are static, from a node-based level set (docs/design.md §1.9: without a solid no level set, cut-cell
// geometry beyond the trivial one, extrapolation or collision work is done).
#include <anydim/baseline/mac_multilinear.hpp>
#include <anydim/core/timer.hpp>
#include <anydim/fluid/advection.hpp>
#include <anydim/fluid/extrapolation.hpp>
#include <anydim/fluid/forces.hpp>
#include <anydim/fluid/interpolant_builder.hpp>
#include <anydim/fluid/projection.hpp>
#include <anydim/grid/level_set.hpp>
#include <anydim/particles/collision.hpp>
#include <anydim/particles/emitter.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace anydim {

/// A smoke source: in the cells whose centre lies in [lo, hi] (and shape <= 0 if given) and that
/// hold fluid, density and temperature are raised to at least the given values each step.
template <int D>
struct SmokeSource {
  Vec<D> lo = Vec<D>::Zero(), hi = Vec<D>::Zero();
  double density = 1.0;
  double temperature = 1.0;
  std::function<double(const Vec<D>&)> shape = {};
};

template <int D>
requires GridDimension<D>
struct SmokeConfig {
  SmokeConfig() = default;
  explicit SmokeConfig(const Lattice<D>& lat) : lattice(lat) {}

  Lattice<D> lattice;
  ExteriorBoundary<D> walls = ExteriorBoundary<D>::closed_box();
  WallVelocities<D> wall_velocity{}; ///< normal velocity on inflow walls (along +axis)
  double fluid_density = 1.0;        ///< rho of eq. 9.5
  Vec<D> gravity = Vec<D>::Zero();   ///< acceleration on the whole fluid (balanced by pressure)
  Buoyancy<D> buoyancy{};
  AdvectionScheme velocity_advection = AdvectionScheme::semi_lagrangian;
  AdvectionScheme scalar_advection = AdvectionScheme::semi_lagrangian;
  /// false: the velocity is not self-advected (a frozen flow that the projection keeps divergence
  /// free: the steady obstacle experiments of thesis Fig. 11.7 / 12.7 / 13.5).
  bool advect_velocity = true;
  CutCellProjectionOptions projection{};
  int extrapolation_layers = 3; ///< face layers filled inside solids after the projection
  TraceOptions particle_trace = [] {
    TraceOptions o;
    o.scheme = RungeKutta::rk3_ralston;
    o.cfl = 0.5; // §13.3: at most half a cell per substep
    return o;
  }();
  CollisionOptions collision{};
  std::vector<SmokeSource<D>> sources;
  std::vector<ParticleEmitter<D>> emitters;
  std::vector<ForceCallback<D>> forces;
};

/// What one step did.
template <int D>
struct SmokeStepReport {
  double time = 0.0; ///< simulation time after the step
  ProjectionReport projection;
  ParticleStageReport particles;
  std::int64_t emitted = 0;
  std::int64_t particle_count = 0; ///< particles in the simulation after the step (active + frozen)
};

template <int D>
requires GridDimension<D>
class SmokeSolver {
public:
  static constexpr int dimension = D;

  /// No solid. Throws input_error for a bad configuration (see CutCellProjection).
  explicit SmokeSolver(SmokeConfig<D> cfg) : cfg_(std::move(cfg)) { init(nullptr); }
  /// A static solid given by its nodal level set on cfg.lattice.
  SmokeSolver(SmokeConfig<D> cfg, NodeLevelSet<D> solid) : cfg_(std::move(cfg)) {
    if (!(solid.lattice() == cfg_.lattice))
      raise<input_error>("SmokeSolver: the solid level set lives on a different lattice");
    init(std::make_unique<NodeLevelSet<D>>(std::move(solid)));
  }
  /// A static solid given by any signed distance (sampled at the nodes).
  template <SignedDistance S>
  requires(S::dimension == D && !std::is_same_v<S, NodeLevelSet<D>>)
      SmokeSolver(SmokeConfig<D> cfg, const S& solid)
      : SmokeSolver(cfg, NodeLevelSet<D>::sample(cfg.lattice, solid)) {}

  SmokeSolver(const SmokeSolver&) = delete;
  SmokeSolver& operator=(const SmokeSolver&) = delete;
  SmokeSolver(SmokeSolver&&) = default;
  SmokeSolver& operator=(SmokeSolver&&) = default;

  /// One step of Algorithm 1 with the given interpolant builder for particle advection.
  /// Throws input_error for a bad dt; step_error / solver_error when a stage fails (the state is
  /// then the one after the last completed stage).
  template <class Builder = DirectInterpolation>
  requires InterpolantBuilder<Builder, D> SmokeStepReport<D> step(double dt, Builder&& build = {}) {
    if (!(dt > 0.0) || !std::isfinite(dt)) raise<input_error>("SmokeSolver::step: dt = ", dt, " (need > 0)");
    SmokeStepReport<D> rep;
    rep.emitted = emit(dt);
    apply_forces(dt);
    rep.projection = project(dt);
    extrapolate();
    rep.particles = advect_particles(dt, std::forward<Builder>(build));
    advect_scalars(dt);
    advect_velocity(dt);
    time_ += dt;
    rep.time = time_;
    rep.particle_count =
        static_cast<std::int64_t>(particles_.size() - particles_.count(ParticleState::removed));
    ++steps_;
    return rep;
  }

  // ---- the stages (public: a caller may run them separately) ---------------------------------
  /// Sources and emitters. Returns the number of particles emitted.
  std::int64_t emit(double dt);

  /// Gravity, buoyancy and user forces (Algorithm 1, line 2). Returns false when skipped.
  bool apply_forces(double dt);

  /// Cut-cell pressure projection (Algorithm 1, line 3).
  ProjectionReport project(double dt);

  /// Extrapolates the projected velocities into solid faces (no-op without a solid).
  void extrapolate();

  /// Builds the interpolant from the projected velocities and advects the particles through it
  /// (Algorithm 1, lines 4-8). Skipped (with "psi construction") when there are no active particles.
  template <class Builder = DirectInterpolation>
  requires InterpolantBuilder<Builder, D> ParticleStageReport advect_particles(double dt,
                                                                               Builder&& build = {}) {
    ParticleStageReport rep;
    if (particles_.count(ParticleState::active) == 0) {
      timer_.skip("psi construction");
      timer_.skip("particle advection");
      return rep;
    }
    const long psi_calls = timer_.has("psi construction") ? timer_.at("psi construction").calls : 0;
    const InterpolantContext<D> ctx{
        u_, projection_->face_weights(), *geometry_, cfg_.walls, solid_.get(), timer_, time_};
    const auto field = build(ctx);
    static_assert(VelocityField<std::decay_t<decltype(field)>>,
                  "the interpolant builder must return a VelocityField");
    if (!timer_.has("psi construction") || timer_.at("psi construction").calls == psi_calls)
      timer_.skip("psi construction");
    auto sc = timer_.scope("particle advection");
    TraceOptions to = cfg_.particle_trace;
    to.cell_width = cfg_.lattice.h();
    const auto domain = ParticleDomain<D>::of(cfg_.lattice, cfg_.walls);
    if (solid_)
      rep = advance_particles(field, particles_, dt, to, domain, solid_.get(), cfg_.collision);
    else
      rep = advance_particles(field, particles_, dt, to, domain);
    counters_ += rep.counters;
    particles_.compact();
    return rep;
  }

  /// Density and temperature through the projected velocity (skipped when both are 0 / ambient).
  void advect_scalars(double dt);

  /// Velocity self-advection (Algorithm 1, line 10); skipped for a field at rest or when
  /// config().advect_velocity is false.
  void advect_velocity(double dt);

  // ---- state ------------------------------------------------------------------------------------
  [[nodiscard]] const SmokeConfig<D>& config() const { return cfg_; }
  [[nodiscard]] SmokeConfig<D>& config() { return cfg_; }
  [[nodiscard]] const Lattice<D>& lattice() const { return cfg_.lattice; }
  [[nodiscard]] FaceField<D>& velocity() { return u_; }
  [[nodiscard]] const FaceField<D>& velocity() const { return u_; }
  [[nodiscard]] CellField<D>& pressure() { return p_; }
  [[nodiscard]] const CellField<D>& pressure() const { return p_; }
  [[nodiscard]] CellField<D>& density() { return density_; }
  [[nodiscard]] const CellField<D>& density() const { return density_; }
  [[nodiscard]] CellField<D>& temperature() { return temperature_; }
  [[nodiscard]] const CellField<D>& temperature() const { return temperature_; }
  [[nodiscard]] ParticleSet<D>& particles() { return particles_; }
  [[nodiscard]] const ParticleSet<D>& particles() const { return particles_; }
  [[nodiscard]] const CutCellGeometry<D>& geometry() const { return *geometry_; }
  [[nodiscard]] const NodeLevelSet<D>* solid() const { return solid_.get(); }
  [[nodiscard]] const CutCellProjection<D>& projection() const { return *projection_; }
  [[nodiscard]] const ProjectionReport& last_projection() const { return last_projection_; }
  [[nodiscard]] const CollisionCounters& collisions() const { return counters_; }
  [[nodiscard]] StageTimer& timer() { return timer_; }
  [[nodiscard]] const StageTimer& timer() const { return timer_; }
  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] long steps() const { return steps_; }

private:
  void init(std::unique_ptr<NodeLevelSet<D>> solid);
  static double max_abs_offset(const CellField<D>& f, double ref);

  SmokeConfig<D> cfg_;
  std::unique_ptr<NodeLevelSet<D>> solid_;
  std::unique_ptr<CutCellGeometry<D>> geometry_;
  std::unique_ptr<CutCellProjection<D>> projection_;
  FaceField<D> u_;
  CellField<D> p_, density_, temperature_;
  ParticleSet<D> particles_;
  CollisionCounters counters_;
  ProjectionReport last_projection_;
  StageTimer timer_;
  double time_ = 0.0;
  long steps_ = 0;
};

template <int D>
requires GridDimension<D> std::int64_t SmokeSolver<D>::emit(double dt) {
  if (cfg_.sources.empty() && cfg_.emitters.empty()) {
    timer_.skip("sources");
    return 0;
  }
  auto sc = timer_.scope("sources");
  const auto& V = geometry_->cell_fractions()[0];
  for (const auto& s : cfg_.sources)
    density_[0].for_each([&](const IVec<D>& i) {
      if (V(i) <= 0.0) return;
      const Vec<D> x = cfg_.lattice.center(all_axes<D>, i);
      for (int a = 0; a < D; ++a)
        if (x[a] < s.lo[a] || x[a] > s.hi[a]) return;
      if (s.shape && !(s.shape(x) <= 0.0)) return;
      density_[0](i) = std::max(density_[0](i), s.density);
      temperature_[0](i) = std::max(temperature_[0](i), s.temperature);
    });
  std::int64_t n = 0;
  for (auto& e : cfg_.emitters)
    n += solid_ ? e.emit(particles_, dt, *solid_) : e.emit(particles_, dt);
  return n;
}

template <int D>
requires GridDimension<D>
bool SmokeSolver<D>::apply_forces(double dt) {
  const bool grav = cfg_.gravity.squaredNorm() > 0.0;
  const bool buoy =
      (cfg_.buoyancy.alpha != 0.0 || cfg_.buoyancy.beta != 0.0) && cfg_.buoyancy.up.squaredNorm() > 0.0 &&
      (density_[0].max_abs() > 0.0 || max_abs_offset(temperature_, cfg_.buoyancy.ambient_temperature) > 0.0);
  if (!grav && !buoy && cfg_.forces.empty()) {
    timer_.skip("forces");
    return false;
  }
  auto sc = timer_.scope("forces");
  if (grav) add_gravity(u_, cfg_.gravity, dt);
  if (buoy) add_buoyancy(u_, density_, temperature_, cfg_.buoyancy, dt);
  for (const auto& f : cfg_.forces)
    add_force(u_, f, time_, dt);
  return true;
}

template <int D>
requires GridDimension<D> ProjectionReport SmokeSolver<D>::project(double dt) {
  auto sc = timer_.scope("projection");
  const ProjectionReport r = projection_->project(u_, p_, dt, cfg_.fluid_density);
  timer_.add_iterations("projection", r.solve.iterations);
  last_projection_ = r;
  return r;
}

template <int D>
requires GridDimension<D>
void SmokeSolver<D>::extrapolate() {
  if (!solid_ || cfg_.extrapolation_layers <= 0) {
    timer_.skip("extrapolation");
    return;
  }
  auto sc = timer_.scope("extrapolation");
  extrapolate_velocity(u_, projection_->face_weights(), cfg_.extrapolation_layers);
}

template <int D>
requires GridDimension<D>
void SmokeSolver<D>::advect_scalars(double dt) {
  const bool has_density = density_[0].max_abs() > 0.0;
  const bool has_temperature = max_abs_offset(temperature_, cfg_.buoyancy.ambient_temperature) > 0.0;
  if (!has_density && !has_temperature) {
    timer_.skip("scalar advection");
    return;
  }
  auto sc = timer_.scope("scalar advection");
  const MacMultilinear<D> v(u_);
  if (has_density) advect_scalar(density_, v, dt, cfg_.scalar_advection);
  if (has_temperature) advect_scalar(temperature_, v, dt, cfg_.scalar_advection);
}

template <int D>
requires GridDimension<D>
void SmokeSolver<D>::advect_velocity(double dt) {
  if (!cfg_.advect_velocity || u_.max_abs() == 0.0) {
    timer_.skip("velocity advection");
    return;
  }
  auto sc = timer_.scope("velocity advection");
  anydim::advect_velocity(u_, dt, cfg_.velocity_advection);
}

template <int D>
requires GridDimension<D>
void SmokeSolver<D>::init(std::unique_ptr<NodeLevelSet<D>> solid) {
  solid_ = std::move(solid);
  if (!(cfg_.fluid_density > 0.0) || !std::isfinite(cfg_.fluid_density))
    raise<input_error>("SmokeSolver: fluid density ", cfg_.fluid_density, " is not positive");
  for (int a = 0; a < D; ++a) {
    require_finite(cfg_.gravity[a], "SmokeSolver: gravity");
    require_finite(cfg_.buoyancy.up[a], "SmokeSolver: buoyancy up vector");
  }
  geometry_ = solid_ ? std::make_unique<CutCellGeometry<D>>(*solid_)
                     : std::make_unique<CutCellGeometry<D>>(cfg_.lattice);
  projection_ =
      std::make_unique<CutCellProjection<D>>(*geometry_, cfg_.walls, cfg_.wall_velocity, cfg_.projection);
  u_ = FaceField<D>(cfg_.lattice);
  p_ = CellField<D>(cfg_.lattice);
  density_ = CellField<D>(cfg_.lattice);
  temperature_ = CellField<D>(cfg_.lattice, 0, cfg_.buoyancy.ambient_temperature);
  projection_->apply_face_conditions(u_);
}

template <int D>
requires GridDimension<D>
double SmokeSolver<D>::max_abs_offset(const CellField<D>& f, double ref) {
  double m = 0.0;
  f[0].for_each([&](const IVec<D>& i) { m = std::max(m, std::abs(f[0](i) - ref)); });
  return m;
}

} // namespace anydim
