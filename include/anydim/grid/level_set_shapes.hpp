#pragma once
// Analytic signed distances (models of SignedDistance), one code path over D: spheres (disks in
// 2D), axis-aligned boxes, half spaces, CSG combinations (union, intersection, difference,
// complement) and rigid / uniformly scaled transforms. Negative inside the solid (level_set_concepts.hpp).
//
// Sphere, box, half space and the rigid / uniform-scale transforms give the exact Euclidean signed
// distance; CSG combinations give the usual min/max bounds (exact sign, exact zero set).
#include <anydim/core/errors.hpp>
#include <anydim/grid/level_set_concepts.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

namespace anydim {

/// Ball of radius r about c (a disk in 2D): |x - c| - r.
template <int D>
requires GridDimension<D>
struct Sphere {
  static constexpr int dimension = D;
  Vec<D> center = Vec<D>::Zero();
  double radius = 1.0;

  Sphere() = default;
  /// Throws input_error for a non-positive or non-finite radius or a non-finite centre.
  Sphere(const Vec<D>& c, double r) : center(c), radius(r) {
    if (!(r > 0.0) || !std::isfinite(r))
      raise<input_error>("Sphere: radius ", r, " is not positive and finite");
    for (int a = 0; a < D; ++a)
      require_finite(c[a], "Sphere centre");
  }
  [[nodiscard]] double distance(const Vec<D>& x) const { return (x - center).norm() - radius; }
};

/// Axis-aligned box [lo, hi] with the exact signed distance (negative inside).
template <int D>
requires GridDimension<D>
struct Box {
  static constexpr int dimension = D;
  Vec<D> lo = Vec<D>::Zero();
  Vec<D> hi = Vec<D>::Ones();

  Box() = default;
  /// Throws input_error unless lo < hi on every axis (finite).
  Box(const Vec<D>& l, const Vec<D>& h) : lo(l), hi(h) {
    for (int a = 0; a < D; ++a) {
      require_finite(l[a], "Box lower corner");
      require_finite(h[a], "Box upper corner");
      if (!(l[a] < h[a]))
        raise<input_error>("Box: lower corner ", l[a], " is not below upper corner ", h[a], " on axis ", a);
    }
  }
  [[nodiscard]] double distance(const Vec<D>& x) const {
    const Vec<D> c = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    const Vec<D> q = (x - c).cwiseAbs() - half;
    const double outside = q.cwiseMax(0.0).norm();
    const double inside = std::min(q.maxCoeff(), 0.0);
    return outside + inside;
  }
};

/// Solid half space {x : n . x <= offset} (n normalised on construction): n . x - offset.
template <int D>
requires GridDimension<D>
struct HalfSpace {
  static constexpr int dimension = D;
  Vec<D> normal = Vec<D>::UnitX();
  double offset = 0.0;

  HalfSpace() = default;
  /// Throws input_error for a zero or non-finite normal.
  HalfSpace(const Vec<D>& n, double off) : offset(off) {
    const double l = n.norm();
    if (!(l > 0.0) || !std::isfinite(l)) raise<input_error>("HalfSpace: normal has length ", l);
    require_finite(off, "HalfSpace offset");
    normal = n / l;
  }
  [[nodiscard]] double distance(const Vec<D>& x) const { return normal.dot(x) - offset; }
};

/// Solid union A u B: min(a, b).
template <SignedDistance A, SignedDistance B>
requires(A::dimension == B::dimension) struct Union {
  static constexpr int dimension = A::dimension;
  A a;
  B b;
  [[nodiscard]] double distance(const Vec<dimension>& x) const {
    return std::min<double>(a.distance(x), b.distance(x));
  }
};

/// Solid intersection A n B: max(a, b).
template <SignedDistance A, SignedDistance B>
requires(A::dimension == B::dimension) struct Intersection {
  static constexpr int dimension = A::dimension;
  A a;
  B b;
  [[nodiscard]] double distance(const Vec<dimension>& x) const {
    return std::max<double>(a.distance(x), b.distance(x));
  }
};

/// Solid difference A \ B: max(a, -b).
template <SignedDistance A, SignedDistance B>
requires(A::dimension == B::dimension) struct Difference {
  static constexpr int dimension = A::dimension;
  A a;
  B b;
  [[nodiscard]] double distance(const Vec<dimension>& x) const {
    return std::max<double>(a.distance(x), -b.distance(x));
  }
};

/// Complement: the solid is everything outside S (e.g. fluid inside a spherical container).
template <SignedDistance S>
struct Complement {
  static constexpr int dimension = S::dimension;
  S s;
  [[nodiscard]] double distance(const Vec<dimension>& x) const { return -s.distance(x); }
};

/// Rigid motion then uniform scale: the solid S mapped by x -> scale * R x + t, with R a rotation.
/// distance(x) = scale * s.distance(R^T (x - t) / scale) (exact when S is exact).
template <SignedDistance S>
struct Transformed {
  static constexpr int dimension = S::dimension;
  using Matrix = Eigen::Matrix<double, dimension, dimension>;
  S s;
  Matrix rotation = Matrix::Identity();
  Vec<dimension> translation = Vec<dimension>::Zero();
  double scale = 1.0;

  Transformed() = default;
  /// Throws input_error unless R is a proper rotation (R^T R = I, det R = 1, to 1e-9) and scale > 0.
  Transformed(S shape, const Matrix& R, const Vec<dimension>& t, double k = 1.0)
      : s(std::move(shape)), rotation(R), translation(t), scale(k) {
    const double orth = (R.transpose() * R - Matrix::Identity()).norm();
    if (!(orth <= 1e-9) || !(std::abs(R.determinant() - 1.0) <= 1e-9))
      raise<input_error>("Transformed: matrix is not a rotation (|R^T R - I| = ", orth,
                         ", det = ", R.determinant(), ")");
    if (!(k > 0.0) || !std::isfinite(k))
      raise<input_error>("Transformed: scale ", k, " is not positive and finite");
    for (int a = 0; a < dimension; ++a)
      require_finite(t[a], "Transformed translation");
  }
  [[nodiscard]] double distance(const Vec<dimension>& x) const {
    return scale * s.distance(rotation.transpose() * (x - translation) / scale);
  }
};

// ---- builders -------------------------------------------------------------------------------
template <SignedDistance A, SignedDistance B>
Union<A, B> unite(A a, B b) {
  return {std::move(a), std::move(b)};
}
template <SignedDistance A, SignedDistance B, SignedDistance C, SignedDistance... R>
auto unite(A a, B b, C c, R... r) {
  return unite(unite(std::move(a), std::move(b)), std::move(c), std::move(r)...);
}
template <SignedDistance A, SignedDistance B>
Intersection<A, B> intersect(A a, B b) {
  return {std::move(a), std::move(b)};
}
template <SignedDistance A, SignedDistance B>
Difference<A, B> subtract(A a, B b) {
  return {std::move(a), std::move(b)};
}
template <SignedDistance S>
Complement<S> complement(S s) {
  return {std::move(s)};
}
template <SignedDistance S>
Transformed<S> translate(S s, const Vec<S::dimension>& t) {
  return Transformed<S>(std::move(s), Transformed<S>::Matrix::Identity(), t);
}
template <SignedDistance S>
Transformed<S> transform(S s, const typename Transformed<S>::Matrix& R, const Vec<S::dimension>& t,
                         double scale = 1.0) {
  return Transformed<S>(std::move(s), R, t, scale);
}

} // namespace anydim
