#pragma once
// The energy-term interface every elastic energy (and every connection energy) implements, and the
// configuration it reads (docs/design.md §1.6-1.8).
//
// The degrees of freedom of an elastic model are one flat vector
//   q = [x_0, y_0, z_0, x_1, ..., z_{n-1} | theta_0, ..., theta_{m-1}],
// vertex positions first, then one material angle per rod edge (m = 0 without rods). An energy term
// is a list of small stencils; stencil i touches `stencil_dofs` entries of q (`dofs(i)`, global
// indices) and evaluates its value, gradient and Hessian there. The integrator sums terms, assembles
// the sparse Hessian on a pattern built once from `dofs`, and calls each term's optional
// `end_step` hook after an accepted step (connections update their incremental angles there).
// A term whose end_step changes what the next step computes also carries that state through a
// checkpoint (integrate/checkpoint.hpp): `state_size` doubles, written by `save_state` and restored
// exactly (bit for bit) by `load_state`; terms without state cost nothing there either.
#include <anydim/elastic/projection.hpp>
#include <anydim/elastic/rod_frames.hpp>

#include <array>
#include <concepts>
#include <cstddef>
#include <Eigen/Core>
#include <span>

namespace anydim {

/// Layout of the DOF vector: 3 per vertex, then one angle per rod edge.
struct DofLayout {
  int vertices = 0;
  int angles = 0;
  [[nodiscard]] constexpr int size() const { return 3 * vertices + angles; }
  [[nodiscard]] constexpr int vertex(int v, int c = 0) const { return 3 * v + c; }
  [[nodiscard]] constexpr int angle(int e) const { return 3 * vertices + e; }
  [[nodiscard]] constexpr bool is_angle(int dof) const { return dof >= 3 * vertices; }
};

/// What an energy term reads: the DOF vector, its layout and the rod frames of the last accepted
/// step (null when the model has no rods).
class Configuration {
public:
  Configuration(const Eigen::VectorXd& q, DofLayout layout, const RodFrames* frames = nullptr)
      : q_(&q), layout_(layout), frames_(frames) {}
  [[nodiscard]] const Eigen::VectorXd& q() const { return *q_; }
  [[nodiscard]] const DofLayout& layout() const { return layout_; }
  [[nodiscard]] const RodFrames* frames() const { return frames_; }
  [[nodiscard]] Vec3 x(int v) const { return q_->segment<3>(3 * v); }
  [[nodiscard]] double theta(int e) const { return (*q_)[layout_.angle(e)]; }
  [[nodiscard]] double operator[](int dof) const { return (*q_)[dof]; }

private:
  const Eigen::VectorXd* q_;
  DofLayout layout_;
  const RodFrames* frames_;
};

/// How much a stencil evaluation computes.
enum class EvalOrder { value = 0, gradient = 1, hessian = 2 };

struct EvalRequest {
  EvalOrder order = EvalOrder::hessian;
  HessianProjection projection = HessianProjection::clamp;
  [[nodiscard]] bool gradient() const { return order != EvalOrder::value; }
  [[nodiscard]] bool hessian() const { return order == EvalOrder::hessian; }
};

/// Value, gradient and Hessian of one stencil with respect to its N local DOFs (ordered as dofs(i)).
template <int N>
struct LocalEnergy {
  double value = 0.0;
  Eigen::Matrix<double, N, 1> gradient;
  Eigen::Matrix<double, N, N> hessian;
  void zero() {
    value = 0.0;
    gradient.setZero();
    hessian.setZero();
  }
};

/// An energy made of fixed-size stencils (see the header comment). `evaluate` returns false when the
/// stencil's configuration is not admissible (degenerate or inverted element for a density that
/// cannot handle it, reversed rod edge within one step); the integrator then backtracks or fails the
/// step. Hessians are symmetric and, unless the request says `none`, projected to PSD per stencil.
template <class T>
concept EnergyTerm = requires(const T& t, std::size_t i, const Configuration& c, const EvalRequest& r,
                              LocalEnergy<T::stencil_dofs>& out) {
  requires T::stencil_dofs >
  0;
  { t.size() } -> std::convertible_to<std::size_t>;
  { t.dofs(i) } -> std::convertible_to<std::array<int, T::stencil_dofs>>;
  { t.evaluate(i, c, r, out) } -> std::same_as<bool>;
};

/// An energy term with per-step state (incremental angles, reference-twist anchors): `end_step` is
/// called once after every accepted step, after the rod frames were transported.
template <class T>
concept SteppedEnergyTerm = EnergyTerm<T> && requires(T& t, const Configuration& c) {
  t.end_step(c);
};

/// An energy term with state that crosses steps (what end_step updates), saved and restored by
/// checkpoints: `state_size()` doubles, a function of the term's structure (its stencils) only, never
/// of the state's values (a checkpoint's header compares it); `save_state(out)` writes exactly that
/// many (out.size() == state_size()); `load_state(in)` restores them, after which every evaluate and
/// end_step computes bit for bit what it computed when they were saved.
template <class T>
concept StatefulEnergyTerm = EnergyTerm<T> &&
    requires(const T& ct, T& t, std::span<double> out, std::span<const double> in) {
  { ct.state_size() } -> std::convertible_to<std::size_t>;
  ct.save_state(out);
  t.load_state(in);
};

/// True when the term reads the time-parallel rod frames (then the model keeps and updates them).
template <class T>
constexpr bool uses_rod_frames() {
  if constexpr (requires { T::uses_rod_frames; })
    return T::uses_rod_frames;
  else
    return false;
}

/// True when the couplings that only this term creates are weak beside the model's other terms
/// (HingeBending: bending couples the two wing vertices of a hinge, which share no triangle, and is
/// orders of magnitude softer than the membrane on the same triangles). The integrator's sparsified
/// preconditioner (IntegratorOptions::sparsified_preconditioner) factorises the Hessian without
/// those couplings, compensated so that it stays positive semi-definite and above the Hessian.
template <class T>
constexpr bool weak_couplings() {
  if constexpr (requires { T::weak_couplings; })
    return T::weak_couplings;
  else
    return false;
}

/// Calls t.end_step(c) when the term has per-step state, nothing otherwise.
template <EnergyTerm T>
void end_step(T& t, const Configuration& c) {
  if constexpr (SteppedEnergyTerm<T>) t.end_step(c);
}

/// The term's checkpoint state size in doubles (0 for a term without state).
template <EnergyTerm T>
std::size_t state_size(const T& t) {
  if constexpr (StatefulEnergyTerm<T>)
    return static_cast<std::size_t>(t.state_size());
  else
    return 0;
}
/// t.save_state(out) for a term with state, nothing otherwise (out is then empty). A term with an
/// end_step hook but no save_state does not compile here: its state would be lost by a checkpoint.
template <EnergyTerm T>
void save_state(const T& t, std::span<double> out) {
  static_assert(!SteppedEnergyTerm<T> || StatefulEnergyTerm<T>,
                "a term with end_step must expose state_size / save_state / load_state to be checkpointed");
  if constexpr (StatefulEnergyTerm<T>) t.save_state(out);
}
/// t.load_state(in) for a term with state, nothing otherwise.
template <EnergyTerm T>
void load_state(T& t, std::span<const double> in) {
  static_assert(!SteppedEnergyTerm<T> || StatefulEnergyTerm<T>,
                "a term with end_step must expose state_size / save_state / load_state to be checkpointed");
  if constexpr (StatefulEnergyTerm<T>) t.load_state(in);
}

} // namespace anydim
