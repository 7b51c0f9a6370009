#pragma once
// Material parameters: Lame constants from Young's modulus and Poisson's ratio, plane-stress
// constants for shells, rod cross-sections (thesis Table 4.1 notation: Y, nu, lambda, mu, h).
#include <anydim/core/errors.hpp>

#include <cmath>
#include <numbers>

namespace anydim {

struct Lame {
  double mu = 0.0;     // shear modulus (Lame's second parameter)
  double lambda = 0.0; // Lame's first parameter
};

inline void check_young_poisson(double young, double poisson, const char* who) {
  if (!(young > 0.0) || !std::isfinite(young))
    raise<input_error>(who, ": Young's modulus must be > 0 (got ", young, ")");
  if (!(poisson > -1.0 && poisson < 0.5))
    raise<input_error>(who, ": Poisson's ratio must lie in (-1, 0.5) (got ", poisson, ")");
}

/// 3D Lame constants: mu = Y / (2(1+nu)), lambda = Y nu / ((1+nu)(1-2nu)).
inline Lame lame_from_young(double young, double poisson) {
  check_young_poisson(young, poisson, "lame_from_young");
  return {young / (2.0 * (1.0 + poisson)), young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson))};
}

/// Plane-stress Lame constants of a thin sheet: mu = Y / (2(1+nu)), lambda = Y nu / (1 - nu^2).
/// With them mu |G|^2 + lambda/2 tr^2 G equals Gingold's membrane density (eq. 4.11) divided by h:
///   1/2 Y/(1-nu^2) ((1-nu) tr(G^2) + nu tr^2 G).
inline Lame plane_stress_lame(double young, double poisson) {
  check_young_poisson(young, poisson, "plane_stress_lame");
  return {young / (2.0 * (1.0 + poisson)), young * poisson / (1.0 - poisson * poisson)};
}

/// Flexural rigidity of a plate, D = Y h^3 / (12 (1 - nu^2)).
inline double flexural_rigidity(double young, double poisson, double thickness) {
  check_young_poisson(young, poisson, "flexural_rigidity");
  return young * thickness * thickness * thickness / (12.0 * (1.0 - poisson * poisson));
}

/// An elliptical rod cross-section with semi-axes a (along the first material director m1) and b.
struct RodCrossSection {
  double a = 0.0;
  double b = 0.0;
  [[nodiscard]] double area() const { return std::numbers::pi * a * b; }
  /// Second moment for curvature in the (t, m1) plane (bending about m2): pi a^3 b / 4.
  [[nodiscard]] double moment1() const { return std::numbers::pi * a * a * a * b / 4.0; }
  /// Second moment for curvature in the (t, m2) plane: pi a b^3 / 4.
  [[nodiscard]] double moment2() const { return std::numbers::pi * a * b * b * b / 4.0; }
  /// Polar moment of area (rotational inertia per unit length and density): pi a b (a^2 + b^2) / 4.
  [[nodiscard]] double polar() const { return std::numbers::pi * a * b * (a * a + b * b) / 4.0; }
  /// Torsion constant of the ellipse, J = pi a^3 b^3 / (a^2 + b^2) (= pi a^4 / 2 for a circle).
  [[nodiscard]] double torsion() const { return std::numbers::pi * a * a * a * b * b * b / (a * a + b * b); }
};

/// Rod stiffnesses (thesis §4.1: "material properties and the shape ... folded into the stiffness
/// coefficients"): k_s = Y A (stretching), B = diag(Y I1, Y I2) (bending), beta = G J (twisting).
struct RodStiffness {
  double stretch = 0.0;
  double bend1 = 0.0;
  double bend2 = 0.0;
  double twist = 0.0;
  static RodStiffness from_material(double young, double poisson, const RodCrossSection& cs) {
    check_young_poisson(young, poisson, "RodStiffness");
    if (!(cs.a > 0.0 && cs.b > 0.0)) raise<input_error>("RodStiffness: cross-section semi-axes must be > 0");
    const double shear = young / (2.0 * (1.0 + poisson));
    return {young * cs.area(), young * cs.moment1(), young * cs.moment2(), shear * cs.torsion()};
  }
};

} // namespace anydim
