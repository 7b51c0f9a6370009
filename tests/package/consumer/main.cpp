// Minimal consumer: builds a 3D lattice, takes d of a random potential and checks d(d psi) = 0.
#include <anydim/grid.hpp>
#include <anydim/kernel.hpp>

#include <cstdio>
#include <random>

int main() {
  anydim::Lattice<3> lat({4, 5, 6}, 0.25);
  anydim::PotentialField<3> psi(lat);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int c = 0; c < 3; ++c)
    for (auto& v : psi[c].storage()) v = U(rng);
  const auto u = anydim::discrete_curl(psi);
  const double div = anydim::max_divergence(u).max_abs;
  std::printf("consumer: max |div curl psi| = %.3e\n", div);
  return div < 1e-12 ? 0 : 1;
}
