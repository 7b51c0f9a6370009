#pragma once
// External forces of Algorithm 1, line 2 (thesis §9.1, eq. 9.2: f / rho), on MAC faces, one code
// path over D: gravity, smoke buoyancy from density and temperature (Fedkiw et al. 2001:
// f = (-alpha s + beta (T - T_ambient)) up), and user force callbacks sampled at face centres.
#include <anydim/core/errors.hpp>
#include <anydim/grid/exterior_derivative.hpp>
#include <anydim/grid/mac.hpp>

#include <functional>

namespace anydim {

/// An acceleration field a(x, t) (force per unit mass) supplied by the user.
template <int D>
using ForceCallback = std::function<Vec<D>(const Vec<D>& x, double t)>;

/// Buoyancy parameters: alpha weighs smoke density (heavier, sinks), beta temperature (rises).
template <int D>
struct Buoyancy {
  double alpha = 0.0;
  double beta = 1.0;
  double ambient_temperature = 0.0;
  Vec<D> up = Vec<D>::Unit(D - 1);
};

/// u_a += dt g_a on every face.
template <int D>
void add_gravity(FaceField<D>& u, const Vec<D>& g, double dt) {
  for (int a = 0; a < D; ++a) {
    require_finite(g[a], "add_gravity: gravity");
    if (g[a] == 0.0) continue;
    auto& ua = normal_component(u, a);
    parallel_for_each_index<D>(ua.extents(), [&](const IVec<D>& i) { ua(i) += dt * g[a]; });
  }
}

/// u_a += dt up_a (-alpha s + beta (T - T_amb)) with s, T averaged from the two cells beside the
/// face (the one cell at a box wall).
template <int D>
void add_buoyancy(FaceField<D>& u, const CellField<D>& density, const CellField<D>& temperature,
                  const Buoyancy<D>& b, double dt) {
  const Lattice<D>& lat = u.lattice();
  for (int a = 0; a < D; ++a) {
    if (b.up[a] == 0.0) continue;
    auto& ua = normal_component(u, a);
    const int n = lat.cells(a);
    parallel_for_each_index<D>(ua.extents(), [&](const IVec<D>& i) {
      IVec<D> lo = i;
      lo[a] -= 1;
      double s = 0.0, T = 0.0;
      int k = 0;
      if (i[a] < n) s += density[0](i), T += temperature[0](i), ++k;
      if (i[a] > 0) s += density[0](lo), T += temperature[0](lo), ++k;
      s /= k;
      T /= k;
      ua(i) += dt * b.up[a] * (-b.alpha * s + b.beta * (T - b.ambient_temperature));
    });
  }
}

/// u_a += dt f_a(x_face, t) for a user acceleration field. Throws step_error for a non-finite value.
template <int D>
void add_force(FaceField<D>& u, const ForceCallback<D>& f, double t, double dt) {
  for (int a = 0; a < D; ++a) {
    auto& ua = normal_component(u, a);
    parallel_for_each_index<D>(ua.extents(), [&](const IVec<D>& i) {
      const double v = f(ua.center(i), t)[a];
      if (!std::isfinite(v)) raise<step_error>("add_force: user force is not finite at a face of axis ", a);
      ua(i) += dt * v;
    });
  }
}

} // namespace anydim
