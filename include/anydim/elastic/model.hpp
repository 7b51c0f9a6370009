#pragma once
// ElasticModel<Terms...>: the DOF layout, lumped masses, rod frames and a compile-time list of
// energy terms of one simulated object (docs/design.md §1.8, 1.9).
//
// The term list is a configuration type: a model without DiscreteElasticRod (or any other term that
// reads rod frames) keeps no frames and does no frame updates (`has_rods` is false at compile time);
// a term type with no stencils costs an empty loop. New terms (e.g. connection energies) extend a
// model with `extend(model, term)`, which returns ElasticModel<Terms..., New>.
//
// Checkpoint state (integrate/checkpoint.hpp): the state that crosses steps is the rod frames
// (RodFrames::save_state, part 0) and every StatefulEnergyTerm's (parts 1..term_count, in term order;
// 0 doubles for a term without state). save_state writes the parts one after the other, load_state
// restores them bit for bit.
#include <anydim/core/errors.hpp>
#include <anydim/elastic/energy_concepts.hpp>
#include <anydim/elastic/rod_frames.hpp>

#include <array>
#include <cstddef>
#include <Eigen/SparseCore>
#include <numeric>
#include <span>
#include <tuple>
#include <utility>
#include <vector>

namespace anydim {

template <EnergyTerm... Terms>
class ElasticModel;

// The bodies of ElasticModel's serial diagnostics and end_step: function templates defined below
// (not implicitly inline members), so an explicit instantiation declaration for a model
// (anydim/precompiled/elastic.hpp) keeps their instantiation -- every term's evaluate -- out of the
// user's TU.
template <class Model>
double model_energy(const Model& m, const Eigen::VectorXd& q);
template <class Model>
Eigen::VectorXd model_gradient(const Model& m, const Eigen::VectorXd& q);
template <class Model>
Eigen::SparseMatrix<double> model_hessian(const Model& m, const Eigen::VectorXd& q,
                                          HessianProjection projection);
template <class Model>
void model_end_step(Model& m, const Eigen::VectorXd& q);

template <EnergyTerm... Terms>
class ElasticModel {
public:
  using terms_type = std::tuple<Terms...>;
  static constexpr std::size_t term_count = sizeof...(Terms);
  static constexpr bool has_rods = (uses_rod_frames<Terms>() || ... || false);

  ElasticModel() = default;
  /// `q0` is the initial DOF vector (layout.size()), `mass` the lumped mass of every DOF (rotational
  /// inertia for angle DOFs).
  ElasticModel(DofLayout layout, Eigen::VectorXd q0, Eigen::VectorXd mass, terms_type terms,
               RodFrames frames = {})
      : layout_(layout), q0_(std::move(q0)), mass_(std::move(mass)), terms_(std::move(terms)),
        frames_(std::move(frames)) {
    if (q0_.size() != layout_.size() || mass_.size() != layout_.size())
      raise<input_error>("ElasticModel: DOF vector (", q0_.size(), ") and masses (", mass_.size(),
                         ") must have the layout's size ", layout_.size());
    for (int i = 0; i < mass_.size(); ++i)
      if (!(mass_[i] >= 0.0) || !std::isfinite(mass_[i]))
        raise<input_error>("ElasticModel: mass of DOF ", i, " is ", mass_[i]);
    if (!q0_.allFinite()) raise<input_error>("ElasticModel: initial DOF vector is not finite");
    if (has_rods && frames_.size() != layout_.angles)
      raise<input_error>("ElasticModel: ", frames_.size(), " rod frames for ", layout_.angles, " angle DOFs");
    if (!has_rods && layout_.angles != 0)
      raise<input_error>("ElasticModel: angle DOFs without a term that uses rod frames");
  }

  [[nodiscard]] const DofLayout& layout() const { return layout_; }
  [[nodiscard]] const Eigen::VectorXd& initial_dofs() const { return q0_; }
  [[nodiscard]] const Eigen::VectorXd& mass() const { return mass_; }
  [[nodiscard]] Eigen::VectorXd& mass() { return mass_; }
  [[nodiscard]] terms_type& terms() { return terms_; }
  [[nodiscard]] const terms_type& terms() const { return terms_; }
  template <std::size_t I>
  [[nodiscard]] auto& term() {
    return std::get<I>(terms_);
  }
  template <std::size_t I>
  [[nodiscard]] const auto& term() const {
    return std::get<I>(terms_);
  }
  template <class T>
  [[nodiscard]] T& term() {
    return std::get<T>(terms_);
  }
  template <class T>
  [[nodiscard]] const T& term() const {
    return std::get<T>(terms_);
  }
  [[nodiscard]] RodFrames& frames() { return frames_; }
  [[nodiscard]] const RodFrames& frames() const { return frames_; }

  /// The configuration energies read for DOF vector q (rod frames only when the model has rods).
  [[nodiscard]] Configuration configuration(const Eigen::VectorXd& q) const {
    return Configuration(q, layout_, has_rods ? &frames_ : nullptr);
  }

  /// Calls f(term) for every term (compile-time unrolled).
  template <class F>
  void for_each_term(F&& f) {
    std::apply([&](auto&... t) { (f(t), ...); }, terms_);
  }
  template <class F>
  void for_each_term(F&& f) const {
    std::apply([&](const auto&... t) { (f(t), ...); }, terms_);
  }

  /// Checkpoint state sizes in doubles: [0] the rod frames (0 without rods), [1 + i] term i.
  [[nodiscard]] std::array<std::size_t, term_count + 1> state_sizes() const {
    std::array<std::size_t, term_count + 1> n{};
    n[0] = has_rods ? frames_.state_size() : 0;
    std::size_t i = 1;
    for_each_term([&](const auto& t) { n[i++] = anydim::state_size(t); });
    return n;
  }
  [[nodiscard]] std::size_t state_size() const {
    const auto n = state_sizes();
    return std::accumulate(n.begin(), n.end(), std::size_t{0});
  }
  /// Writes the parts of state_sizes() one after the other (out.size() == state_size()).
  void save_state(std::span<double> out) const {
    const auto n = check_state(out.size());
    if constexpr (has_rods) frames_.save_state(out.first(n[0]));
    std::size_t at = n[0], i = 1;
    for_each_term([&](const auto& t) {
      anydim::save_state(t, out.subspan(at, n[i]));
      at += n[i++];
    });
  }
  /// Restores what save_state wrote (in.size() == state_size()).
  void load_state(std::span<const double> in) {
    const auto n = check_state(in.size());
    if constexpr (has_rods) frames_.load_state(in.first(n[0]));
    std::size_t at = n[0], i = 1;
    for_each_term([&](auto& t) {
      anydim::load_state(t, in.subspan(at, n[i]));
      at += n[i++];
    });
  }

  /// Total elastic energy at q (serial; the integrator assembles in parallel).
  [[nodiscard]] double energy(const Eigen::VectorXd& q) const { return model_energy(*this, q); }
  /// Gradient of the total elastic energy at q (serial; for diagnostics and tests).
  [[nodiscard]] Eigen::VectorXd gradient(const Eigen::VectorXd& q) const { return model_gradient(*this, q); }
  /// Full symmetric Hessian of the elastic energy at q over all DOFs (serial; for diagnostics,
  /// stability analysis and tests), each stencil projected as `projection` says.
  [[nodiscard]] Eigen::SparseMatrix<double>
  hessian(const Eigen::VectorXd& q, HessianProjection projection = HessianProjection::none) const {
    return model_hessian(*this, q, projection);
  }
  /// After an accepted step at q: transport the rod frames (if any), then every term's end_step.
  void end_step(const Eigen::VectorXd& q) { model_end_step(*this, q); }

private:
  std::array<std::size_t, term_count + 1> check_state(std::size_t size) const {
    const auto n = state_sizes();
    const std::size_t total = std::accumulate(n.begin(), n.end(), std::size_t{0});
    if (size != total)
      raise<input_error>("ElasticModel: state of ", size, " doubles, the model's is ", total);
    return n;
  }

  DofLayout layout_;
  Eigen::VectorXd q0_;
  Eigen::VectorXd mass_;
  terms_type terms_;
  RodFrames frames_;
};

namespace detail {
/// f(dofs, local) for every stencil of every term of m at q, evaluated to `order`.
template <class Model, class F>
void visit_stencils(const Model& m, const Eigen::VectorXd& q, EvalOrder order, HessianProjection projection,
                    F&& f) {
  const Configuration c = m.configuration(q);
  m.for_each_term([&](const auto& t) {
    using T = std::decay_t<decltype(t)>;
    LocalEnergy<T::stencil_dofs> out;
    const EvalRequest req{order, projection};
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (!t.evaluate(i, c, req, out))
        raise<input_error>("ElasticModel: stencil ", i, " is not admissible at this configuration");
      f(t.dofs(i), out);
    }
  });
}
} // namespace detail

template <class Model>
double model_energy(const Model& m, const Eigen::VectorXd& q) {
  double e = 0.0;
  detail::visit_stencils(m, q, EvalOrder::value, HessianProjection::none,
                         [&](const auto&, const auto& local) { e += local.value; });
  return e;
}

template <class Model>
Eigen::VectorXd model_gradient(const Model& m, const Eigen::VectorXd& q) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(m.layout().size());
  detail::visit_stencils(m, q, EvalOrder::gradient, HessianProjection::none,
                         [&](const auto& dofs, const auto& e) {
                           for (std::size_t a = 0; a < dofs.size(); ++a)
                             g[dofs[a]] += e.gradient[static_cast<Eigen::Index>(a)];
                         });
  return g;
}

template <class Model>
Eigen::SparseMatrix<double> model_hessian(const Model& m, const Eigen::VectorXd& q,
                                          HessianProjection projection) {
  std::vector<Eigen::Triplet<double>> trip;
  detail::visit_stencils(m, q, EvalOrder::hessian, projection, [&](const auto& dofs, const auto& e) {
    for (std::size_t a = 0; a < dofs.size(); ++a)
      for (std::size_t b = 0; b < dofs.size(); ++b)
        trip.emplace_back(dofs[a], dofs[b],
                          e.hessian(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)));
  });
  Eigen::SparseMatrix<double> H(m.layout().size(), m.layout().size());
  H.setFromTriplets(trip.begin(), trip.end());
  return H;
}

template <class Model>
void model_end_step(Model& m, const Eigen::VectorXd& q) {
  if constexpr (Model::has_rods) m.frames().update([&](int v) -> Vec3 { return q.segment<3>(3 * v); });
  const Configuration c = m.configuration(q);
  m.for_each_term([&](auto& t) { anydim::end_step(t, c); });
}

/// A model with one more energy term (e.g. a connection energy of the connect module).
template <EnergyTerm New, EnergyTerm... Terms>
ElasticModel<Terms..., New> extend(ElasticModel<Terms...> model, New term) {
  return ElasticModel<Terms..., New>(
      model.layout(), model.initial_dofs(), model.mass(),
      std::tuple_cat(std::move(model.terms()), std::make_tuple(std::move(term))), std::move(model.frames()));
}

} // namespace anydim
