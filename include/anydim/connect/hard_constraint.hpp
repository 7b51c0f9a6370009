#pragma once
// Hard connections (thesis eq. 5.1 and 5.6) as a Lagrange-multiplier policy of the same sides and
// frames as the soft energies, with exact Jacobians, and a Newton solve of the KKT system.
//
// Point (eq. 5.1): the relative orientation Q = M^T N of the two frames must stay at its rest value
// Q_bar. The six dot products of eq. 5.1 (the first two columns of Q) have rank 3 (a rotation has
// three degrees of freedom), which would make the KKT matrix singular; the three independent
// components
//     C = vee(skew(Q Q_bar^T)) = sin(angle) * axis of the deviation rotation Q Q_bar^T
// vanish exactly where eq. 5.1 holds (within a deviation below pi). Curve (eq. 5.6): with both third
// directors along the shared edge only the rotation about it is free, so eq. 5.6 has rank 1 per edge
// and C = n1 . (m2 cos(delta_bar) - m1 sin(delta_bar)) = sin(delta - delta_bar) is its minimal form.
//
// HardPointConstraint<A, B> / HardCurveConstraint<A, B> list constraint rows over fixed stencils
// (the same stencils as PointConnection / CurveConnection) and evaluate C and its Jacobian by the
// same forward mode as the energies (side frames with Dual<P>, C over the frames' rotation vectors with
// Dual<6>, elastic/frame_energy.hpp). solve_static_hard() is a
// Newton method on the KKT system
//     [ H  J^T ] [dx]   [ -(grad E - f) - J^T lambda ]
//     [ J   0  ] [dl] = [ -C                         ]
// over the free DOFs, solved by a sparse LU factorisation (Eigen::SparseLU: the KKT matrix is
// symmetric indefinite; a documented alternative to a CHOLMOD range-space solve), with a
// backtracking line search on an l1 exact-penalty merit function (see the solve).
// The Newton matrix is the exact Lagrangian Hessian (elastic Hessian unprojected, plus
// sum_k lambda_k Hess C_k from the same dual numbers), so the iteration converges quadratically.
// Time stepping: HardConstraintSet hands the same rows to ImplicitEuler::set_constraints, whose
// Newton solves the same KKT system with the incremental potential in place of E - f.x.
#include <anydim/connect/connection_kinds.hpp>
#include <anydim/connect/detail/two_sided.hpp>
#include <anydim/connect/frame.hpp>
#include <anydim/connect/side_concepts.hpp>
#include <anydim/connect/side_variants.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/elastic/energy_concepts.hpp>
#include <anydim/integrate/constraints.hpp>
#include <anydim/integrate/detail/kkt_lu.hpp>

#include <algorithm>
#include <array>
#include <Eigen/SparseCore>
#include <vector>

namespace anydim {

namespace detail {
/// Value and Jacobian (over the stencil) of an R-vector function of the two sides' frames.
template <Side A, Side B, int R, class F>
bool constraint_rows(const A& a, const B& b, int sa, int sb, const Configuration& c, const F& f,
                     Eigen::Matrix<double, R, 1>& C, Eigen::Matrix<double, R, TwoSided<A, B>::dofs>& J) {
  using L = TwoSided<A, B>;
  const RodFrames* frames = c.frames();
  const auto da = side_relative_frame(a, gather(a, c), frames, sa);
  const auto db = side_relative_frame(b, gather(b, c), frames, sb);
  // C over the rotation-vector perturbations of both frames (elastic/frame_energy.hpp)
  using D = Dual<6>;
  const std::array<D, R> v =
      f(perturbed_frame<6>(frame_values(da), 0), perturbed_frame<6>(frame_values(db), 3));
  const Eigen::Matrix<double, 6, L::dofs> Jphi =
      pair_rotation_jacobian<L::dofs, relative_dofs<A>, relative_dofs<B>>(
          da, db, L::template relative_map<A, &L::local_a>(), L::template relative_map<B, &L::local_b>());
  for (int k = 0; k < R; ++k) {
    C[k] = v[static_cast<std::size_t>(k)].value();
    J.row(k) = v[static_cast<std::size_t>(k)].gradient().transpose() * Jphi;
  }
  return C.allFinite() && J.allFinite();
}
} // namespace detail

/// eq. 5.1 in minimal form (header comment), on the stencils of PointConnection<A, B>.
template <PointSide A, PointSide B>
class HardPointConstraint {
  using Layout = detail::TwoSided<A, B>;

public:
  static constexpr int rows = 3;
  static constexpr int stencil_dofs = Layout::dofs;
  struct Stencil {
    A a;
    B b;
    int sign_a = -1, sign_b = 1;
    Eigen::Matrix3d rest = Eigen::Matrix3d::Identity(); // Q_bar = M_bar^T N_bar
    int connection = -1;
  };

  explicit HardPointConstraint(DofLayout layout = {}) : layout_(layout) {}

  std::size_t add(const A& a, const B& b, const Configuration& rest, int connection = -1) {
    Layout::check(a, b, layout_, "HardPointConstraint");
    Stencil st{a, b, -1, 1, Eigen::Matrix3d::Identity(), connection};
    const auto ia = detail::gather(a, rest);
    const auto ib = detail::gather(b, rest);
    if (!a.admissible(ia.x, ia.theta, rest.frames()) || !b.admissible(ib.x, ib.theta, rest.frames()))
      raise<input_error>("HardPointConstraint at vertex ", a.vertex(0),
                         ": a side's frame is undefined at rest");
    const Frame<double> m =
        oriented<double>(a.template frame<double>(ia.x, ia.theta, rest.frames()), st.sign_a);
    const Frame<double> n = b.template frame<double>(ib.x, ib.theta, rest.frames());
    st.rest = relative<double>(m, n);
    stencils_.push_back(st);
    dofs_.push_back(Layout::make_dofs(a, b, layout_));
    return stencils_.size() - 1;
  }
  [[nodiscard]] std::size_t size() const { return stencils_.size(); }
  [[nodiscard]] const std::array<int, stencil_dofs>& dofs(std::size_t i) const { return dofs_[i]; }
  [[nodiscard]] const Stencil& stencil(std::size_t i) const { return stencils_[i]; }

  /// C_i and its Jacobian over dofs(i).
  bool evaluate(std::size_t i, const Configuration& c, Eigen::Matrix<double, rows, 1>& C,
                Eigen::Matrix<double, rows, stencil_dofs>& J) const {
    const Stencil& st = stencils_[i];
    auto f = [&st](const auto& m, const auto& n) {
      using T = typename std::decay_t<decltype(m[0])>::Scalar;
      const Eigen::Matrix<T, 3, 3> D = relative<T>(m, n) * st.rest.transpose().template cast<T>();
      return std::array<T, 3>{T(0.5) * (D(2, 1) - D(1, 2)), T(0.5) * (D(0, 2) - D(2, 0)),
                              T(0.5) * (D(1, 0) - D(0, 1))};
    };
    return detail::constraint_rows<A, B, rows>(st.a, st.b, st.sign_a, st.sign_b, c, f, C, J);
  }
  /// Value, gradient and (exact, unprojected) Hessian of lambda . C_i over dofs(i): the constraint
  /// part of the Lagrangian's Hessian in the KKT system.
  bool lagrangian(std::size_t i, const Configuration& c, const Eigen::Matrix<double, rows, 1>& lambda,
                  LocalEnergy<stencil_dofs>& out) const {
    const Stencil& st = stencils_[i];
    auto f = [&st, &lambda](const auto& m, const auto& n) {
      using T = typename std::decay_t<decltype(m[0])>::Scalar;
      const Eigen::Matrix<T, 3, 3> D = relative<T>(m, n) * st.rest.transpose().template cast<T>();
      return T(0.5 * lambda[0]) * (D(2, 1) - D(1, 2)) + T(0.5 * lambda[1]) * (D(0, 2) - D(2, 0)) +
             T(0.5 * lambda[2]) * (D(1, 0) - D(0, 1));
    };
    return Layout::evaluate(st.a, st.b, st.sign_a, st.sign_b, c,
                            EvalRequest{EvalOrder::hessian, HessianProjection::none}, f, out);
  }

private:
  template <class T>
  static Eigen::Matrix<T, 3, 3> relative(const Frame<T>& m, const Frame<T>& n) {
    Eigen::Matrix<T, 3, 3> Q;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        Q(i, j) = m[static_cast<std::size_t>(i)].dot(n[static_cast<std::size_t>(j)]);
    return Q;
  }
  DofLayout layout_;
  std::vector<Stencil> stencils_;
  std::vector<std::array<int, stencil_dofs>> dofs_;
};

/// eq. 5.6 in minimal form (header comment), one row per shared edge, on CurveConnection's stencils.
template <CurveSide A, CurveSide B>
class HardCurveConstraint {
  using Layout = detail::TwoSided<A, B>;

public:
  static constexpr int rows = 1;
  static constexpr int stencil_dofs = Layout::dofs;
  struct Stencil {
    A a;
    B b;
    double rest_angle = 0.0;
    int connection = -1;
  };

  explicit HardCurveConstraint(DofLayout layout = {}) : layout_(layout) {}

  std::size_t add(const A& a, const B& b, const Configuration& rest, int connection = -1) {
    Layout::check(a, b, layout_, "HardCurveConstraint");
    const auto ia = detail::gather(a, rest);
    const auto ib = detail::gather(b, rest);
    if (!a.admissible(ia.x, ia.theta, rest.frames()) || !b.admissible(ib.x, ib.theta, rest.frames()))
      raise<input_error>("HardCurveConstraint on edge ", a.vertex(0), "-", a.vertex(1),
                         ": a side's frame is undefined at rest");
    const double d = curve_angle<double>(a.template frame<double>(ia.x, ia.theta, rest.frames()),
                                         b.template frame<double>(ib.x, ib.theta, rest.frames()), 0.0);
    stencils_.push_back({a, b, d, connection});
    dofs_.push_back(Layout::make_dofs(a, b, layout_));
    return stencils_.size() - 1;
  }
  [[nodiscard]] std::size_t size() const { return stencils_.size(); }
  [[nodiscard]] const std::array<int, stencil_dofs>& dofs(std::size_t i) const { return dofs_[i]; }

  bool evaluate(std::size_t i, const Configuration& c, Eigen::Matrix<double, rows, 1>& C,
                Eigen::Matrix<double, rows, stencil_dofs>& J) const {
    const Stencil& st = stencils_[i];
    const double cr = std::cos(st.rest_angle), sr = std::sin(st.rest_angle);
    auto f = [cr, sr](const auto& m, const auto& n) {
      using T = typename std::decay_t<decltype(m[0])>::Scalar;
      return std::array<T, 1>{n[0].dot(Vec3T<T>(m[1] * cr - m[0] * sr))}; // sin(delta - delta_bar)
    };
    return detail::constraint_rows<A, B, rows>(st.a, st.b, 1, 1, c, f, C, J);
  }
  bool lagrangian(std::size_t i, const Configuration& c, const Eigen::Matrix<double, rows, 1>& lambda,
                  LocalEnergy<stencil_dofs>& out) const {
    const Stencil& st = stencils_[i];
    const double cr = std::cos(st.rest_angle), sr = std::sin(st.rest_angle), l = lambda[0];
    auto f = [cr, sr, l](const auto& m, const auto& n) {
      using T = typename std::decay_t<decltype(m[0])>::Scalar;
      return T(l) * n[0].dot(Vec3T<T>(m[1] * cr - m[0] * sr));
    };
    return Layout::evaluate(st.a, st.b, 1, 1, c, EvalRequest{EvalOrder::hessian, HessianProjection::none}, f,
                            out);
  }

private:
  DofLayout layout_;
  std::vector<Stencil> stencils_;
  std::vector<std::array<int, stencil_dofs>> dofs_;
};

namespace detail {
template <class K>
struct hard_term_of;
template <class A, class B>
struct hard_term_of<PointKind<A, B>> {
  using type = HardPointConstraint<A, B>;
};
template <class A, class B>
struct hard_term_of<CurveKind<A, B>> {
  using type = HardCurveConstraint<A, B>;
};
template <class Kinds>
struct hard_terms_of;
template <class... K>
struct hard_terms_of<ConnectionKinds<K...>> {
  using type = std::tuple<typename hard_term_of<K>::type...>;
};
} // namespace detail

/// The hard constraint terms of the connection kinds Kinds (one HardPointConstraint /
/// HardCurveConstraint per kind, in Kinds' order): a model whose ConnectionKinds exclude a kind
/// cannot hold that kind's hard connections either, and instantiates none of its stencils.
template <class Kinds>
using HardTerms = typename detail::hard_terms_of<Kinds>::type;
/// The hard constraint terms for every side pair the builder makes (AllConnectionKinds).
using HardConstraintTerms = HardTerms<AllConnectionKinds>;

// The functions over hard terms below are templates over the tuple's element types: a TU that
// includes this header without using hard connections instantiates none of the constraint stencils
// (they were ~40 % of a rod + shell scene's TU).

/// Number of constraint rows of a HardConstraintTerms tuple.
template <class... H>
int constraint_rows(const std::tuple<H...>& hard) {
  int m = 0;
  std::apply(
      [&](const auto&... t) { ((m += static_cast<int>(t.size()) * std::decay_t<decltype(t)>::rows), ...); },
      hard);
  return m;
}

/// Calls f(term, i, row) for every stencil i of every hard term; row is its first constraint row.
template <class F, class... H>
void for_each_hard_stencil(const std::tuple<H...>& hard, F&& f) {
  int row = 0;
  std::apply(
      [&](const auto&... t) {
        (
            [&](const auto& term) {
              for (std::size_t i = 0; i < term.size(); ++i) {
                f(term, i, row);
                row += std::decay_t<decltype(term)>::rows;
              }
            }(t),
            ...);
      },
      hard);
}

/// Constraint values C (m) and sparse Jacobian J (m x layout.size()) of every hard term at c.
template <class... H>
bool evaluate_constraints(const std::tuple<H...>& hard, const Configuration& c, Eigen::VectorXd& C,
                          Eigen::SparseMatrix<double>& J) {
  C.resize(constraint_rows(hard));
  std::vector<Eigen::Triplet<double>> trip;
  bool ok = true;
  for_each_hard_stencil(hard, [&](const auto& term, std::size_t i, int row) {
    using T = std::decay_t<decltype(term)>;
    Eigen::Matrix<double, T::rows, 1> Ci;
    Eigen::Matrix<double, T::rows, T::stencil_dofs> Ji;
    ok = term.evaluate(i, c, Ci, Ji) && ok;
    const auto d = term.dofs(i);
    for (int r = 0; r < T::rows; ++r) {
      C[row + r] = Ci[r];
      for (int a = 0; a < T::stencil_dofs; ++a)
        if (Ji(r, a) != 0.0) trip.emplace_back(row + r, d[static_cast<std::size_t>(a)], Ji(r, a));
    }
  });
  J.resize(C.size(), c.layout().size());
  J.setFromTriplets(trip.begin(), trip.end()); // duplicates (shared DOFs) are summed
  return ok;
}

/// Appends the triplets (global DOFs) of sum_k lambda_k Hess C_k at c, the constraints' part of the
/// Lagrangian Hessian (exact, unprojected). lambda has constraint_rows(hard) entries.
template <class... H>
bool constraint_hessian(const std::tuple<H...>& hard, const Configuration& c, const Eigen::VectorXd& lambda,
                        std::vector<Eigen::Triplet<double>>& out) {
  bool ok = true;
  for_each_hard_stencil(hard, [&](const auto& term, std::size_t i, int row) {
    using T = std::decay_t<decltype(term)>;
    LocalEnergy<T::stencil_dofs> le;
    if (!term.lagrangian(i, c, lambda.segment<T::rows>(row), le)) {
      ok = false;
      return;
    }
    const auto d = term.dofs(i);
    for (int a = 0; a < T::stencil_dofs; ++a)
      for (int b = 0; b < T::stencil_dofs; ++b)
        if (le.hessian(a, b) != 0.0)
          out.emplace_back(d[static_cast<std::size_t>(a)], d[static_cast<std::size_t>(b)], le.hessian(a, b));
  });
  return ok;
}

/// The hard connections of a model as ImplicitEuler's equality constraints (set_constraints): the
/// same rows and derivatives as solve_static_hard, inside every implicit Euler Newton solve. Terms
/// is the hard-terms tuple (ConnectedModel::hard_type: HardTerms of the model's ConnectionKinds).
template <class Model, class Terms = HardConstraintTerms>
class HardConstraintSet final : public EqualityConstraints {
public:
  HardConstraintSet(const Model& model, const Terms& hard) : model_(&model), hard_(&hard) {}
  [[nodiscard]] int rows() const override { return constraint_rows(*hard_); }
  bool evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& C, Eigen::SparseMatrix<double>& J) const override {
    return evaluate_constraints(*hard_, model_->configuration(x), C, J) && C.allFinite();
  }
  bool lagrangian_hessian(const Eigen::VectorXd& x, const Eigen::VectorXd& lambda,
                          std::vector<Eigen::Triplet<double>>& out) const override {
    return constraint_hessian(*hard_, model_->configuration(x), lambda, out);
  }
  bool solve_kkt(const Eigen::SparseMatrix<double>& K, const Eigen::VectorXd& rhs,
                 Eigen::VectorXd& step) const override {
    return detail::solve_kkt_lu(K, rhs, step);
  }

private:
  const Model* model_;
  const Terms* hard_;
};

struct HardSolveReport {
  int iterations = 0;
  double constraint_norm = 0.0; // max |C| at the solution
  double residual = 0.0;        // || grad E - f + J^T lambda || over the free DOFs
  Eigen::VectorXd multipliers;  // lambda (one per constraint row)
};

/// Static equilibrium of `model` (energy E, external force f) under the hard constraints, with the
/// DOFs where fixed[d] != 0 held at their values in q (header comment). q is updated in place;
/// throws solver_error when Newton does not converge.
template <class Model, class... Terms>
HardSolveReport solve_static_hard(const Model& model, const std::tuple<Terms...>& hard, Eigen::VectorXd& q,
                                  const std::vector<char>& fixed, const Eigen::VectorXd& f,
                                  int max_iterations = 100, double tolerance = 1e-10) {
  const int n = model.layout().size();
  if (q.size() != n || f.size() != n || static_cast<int>(fixed.size()) != n)
    raise<input_error>("solve_static_hard: q, f and fixed must have the model's DOF count ", n);
  std::vector<int> free_index(static_cast<std::size_t>(n), -1), free;
  for (int d = 0; d < n; ++d)
    if (!fixed[static_cast<std::size_t>(d)]) {
      free_index[static_cast<std::size_t>(d)] = static_cast<int>(free.size());
      free.push_back(d);
    }
  const int nf = static_cast<int>(free.size()), m = constraint_rows(hard);
  HardSolveReport rep;
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(m);
  double mu = 0.0; // l1 penalty weight of the merit function (kept non-decreasing)
  auto residual = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& lam, Eigen::VectorXd& r,
                      Eigen::SparseMatrix<double>* Jout) {
    Eigen::VectorXd C;
    Eigen::SparseMatrix<double> J;
    if (!evaluate_constraints(hard, model.configuration(x), C, J)) return false;
    const Eigen::VectorXd g = model.gradient(x) - f + J.transpose() * lam;
    r.resize(nf + m);
    for (int i = 0; i < nf; ++i)
      r[i] = g[free[static_cast<std::size_t>(i)]];
    r.tail(m) = C;
    if (Jout) *Jout = J;
    return r.allFinite();
  };
  Eigen::VectorXd r;
  Eigen::SparseMatrix<double> J;
  if (!residual(q, lambda, r, &J))
    raise<solver_error>("solve_static_hard: the start configuration is not admissible");
  for (int it = 0; it < max_iterations; ++it) {
    const Eigen::SparseMatrix<double> H = model.hessian(q, HessianProjection::none);
    std::vector<Eigen::Triplet<double>> trip;
    // the constraints' part of the Lagrangian Hessian, sum_k lambda_k Hess C_k, the elastic Hessian
    // and the constraint Jacobian (integrate/constraints.hpp's KKT helpers)
    std::vector<Eigen::Triplet<double>> global;
    if (!constraint_hessian(hard, model.configuration(q), lambda, global))
      raise<solver_error>("solve_static_hard: constraint not admissible");
    for (int k = 0; k < H.outerSize(); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator e(H, k); e; ++e)
        global.emplace_back(static_cast<int>(e.row()), static_cast<int>(e.col()), e.value());
    detail::append_free_block(global, free_index, trip);
    detail::append_constraint_jacobian(J, free_index, nf, trip);
    Eigen::SparseMatrix<double> K(nf + m, nf + m);
    K.setFromTriplets(trip.begin(), trip.end());
    K.makeCompressed();
    Eigen::VectorXd step;
    if (!detail::solve_kkt_lu(K, Eigen::VectorXd(-r), step))
      raise<solver_error>("solve_static_hard: the KKT matrix is singular (redundant constraints?)");
    // Line search on the l1 exact-penalty merit (Nocedal & Wright, Numerical Optimization, 2nd ed.,
    // §18.3 and Theorem 18.2)  phi(x) = E(x) - f.x + mu ||C(x)||_1,  mu > ||lambda||_inf.
    // The KKT residual norm is a poor merit here: a stiff stretching mode makes the linearised
    // step stretch the rod edges to second order, so ||r|| at the full Newton step is many times
    // ||r|| at the start while the energy (where that stretch enters squared) decreases. With the
    // residual norm as merit the full step was cut to 1/32 for 40 iterations on a joint that the
    // merit phi solves in a handful (tests/connect/test_hard.cpp). The residual criterion is kept as
    // the alternative acceptance test: near the solution round-off flattens phi, and where the
    // unprojected Lagrangian Hessian makes the step no descent direction of phi (slope >= 0).
    Eigen::VectorXd p_full = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < nf; ++i)
      p_full[free[static_cast<std::size_t>(i)]] = step[i];
    const Eigen::VectorXd l_new = lambda + step.tail(m);
    if (m > 0) mu = std::max(mu, 2.0 * l_new.lpNorm<Eigen::Infinity>());
    const Eigen::VectorXd gE = model.gradient(q) - f;
    const double c1 = m > 0 ? r.tail(m).lpNorm<1>() : 0.0;
    const double slope = gE.dot(p_full) - mu * c1; // directional derivative of phi (J p = -C)
    const double phi0 = model.energy(q) - f.dot(q) + mu * c1;
    double a = 1.0;
    const double r0 = r.norm();
    Eigen::VectorXd qt, lt, rt;
    bool accepted = false;
    for (int k = 0; k < 30; ++k) {
      qt = q + a * p_full;
      lt = lambda + a * step.tail(m);
      bool ok = false;
      try {
        ok = residual(qt, lt, rt, &J);
        if (ok) {
          const double phit = model.energy(qt) - f.dot(qt) + (m > 0 ? mu * rt.tail(m).lpNorm<1>() : 0.0);
          ok = (slope < 0.0 && phit <= phi0 + 1e-4 * a * slope) || rt.norm() < (1.0 - 1e-4 * a) * r0;
        }
      } catch (const input_error&) { // a stencil is not admissible at the trial point
        ok = false;
      }
      if (ok) {
        accepted = true;
        break;
      }
      a *= 0.5;
    }
    rep.iterations = it + 1;
    if (!accepted) break;
    q = qt;
    lambda = lt;
    r = rt;
    if (step.head(nf).lpNorm<Eigen::Infinity>() * a < tolerance &&
        r.tail(m).lpNorm<Eigen::Infinity>() < tolerance) {
      rep.constraint_norm = m > 0 ? r.tail(m).lpNorm<Eigen::Infinity>() : 0.0;
      rep.residual = r.head(nf).norm();
      rep.multipliers = lambda;
      return rep;
    }
  }
  rep.constraint_norm = m > 0 ? r.tail(m).lpNorm<Eigen::Infinity>() : 0.0;
  rep.residual = r.head(nf).norm();
  rep.multipliers = lambda;
  if (rep.constraint_norm < tolerance && rep.residual < 1e-8 * std::max(1.0, f.norm())) return rep;
  raise<solver_error>("solve_static_hard: Newton did not converge (|C| = ", rep.constraint_norm,
                      ", residual ", rep.residual, ") after ", rep.iterations, " iterations");
}

} // namespace anydim
