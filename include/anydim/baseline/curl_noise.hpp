#pragma once
// Curl-Noise (Bridson et al. 2007; thesis §9.3.1): a procedural divergence-free velocity u = curl psi
// of a smooth noise potential psi -- a scalar stream function in 2D, a vector potential in 3D (the
// binomial(D, D-2) components of a (D-2)-form, one code path over D) -- with the three ways of
// making it respect solids and walls:
//   multiplicative (eq. 9.17)      multiplicative_ramp(noise, distance, d0) baseline/curl_noise_ramp.hpp
//   target-corrected (eq. 9.18)    target_corrected_ramp(noise, distance, target, d0)
//   baseline/curl_noise_ramp.hpp additive (eq. 11.8 / 12.12)    AdditiveSolidRamp<CurlNoisePotential<D>>
//   curlflow/solid_ramp.hpp
// around the same SolidBoundary (SolidDistance gives the multiplicative ramps its distance).
//
// The noise: a sum over octaves o = 0..O-1 of W random plane waves per component,
//   psi_c(x) = A sum_o p^o sum_w sin(k_{o,w,c} . x + phase_{o,w,c}) / sqrt(W),
// |k_{o,w,c}| = 2 pi 2^o / wavelength, directions and phases uniformly random (seeded): a smooth,
// band-limited, statistically isotropic noise whose value, gradient and Hessian are analytic, so the
// ramped velocity's Jacobian is exact. (Bridson et al. use Perlin noise; any smooth noise serves,
// and plane waves make the analytic jets trivial and C-infinity.)
#include <anydim/baseline/curl_noise_concepts.hpp>
#include <anydim/core/errors.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace anydim {

struct CurlNoiseOptions {
  double wavelength = 0.25; ///< of the lowest octave
  int octaves = 2;
  int waves = 8;            ///< plane waves per component and octave
  double amplitude = 1.0;   ///< A
  double persistence = 0.5; ///< p: amplitude factor per octave
  unsigned seed = 1;
};

/// The procedural noise potential (see the file comment). Models PotentialFunction.
template <int D>
requires GridDimension<D>
class CurlNoisePotential {
public:
  static constexpr int dimension = D;
  static constexpr int C = potential_components<D>;

  /// Throws input_error for a non-positive wavelength or counts, or non-finite amplitudes.
  explicit CurlNoisePotential(CurlNoiseOptions o = {}) : opt_(o) {
    if (!(o.wavelength > 0.0) || !std::isfinite(o.wavelength))
      raise<input_error>("CurlNoisePotential: wavelength ", o.wavelength, " must be positive and finite");
    if (o.octaves < 1 || o.waves < 1)
      raise<input_error>("CurlNoisePotential: ", o.octaves, " octaves and ", o.waves,
                         " waves (need >= 1 each)");
    if (!std::isfinite(o.amplitude) || !std::isfinite(o.persistence))
      raise<input_error>("CurlNoisePotential: amplitude / persistence not finite");
    std::mt19937 rng(o.seed);
    std::normal_distribution<double> G(0.0, 1.0);
    std::uniform_real_distribution<double> U(0.0, 2.0 * std::numbers::pi);
    double amp = o.amplitude / std::sqrt(double(o.waves));
    for (int oc = 0; oc < o.octaves; ++oc) {
      const double k = 2.0 * std::numbers::pi * std::ldexp(1.0, oc) / o.wavelength;
      for (int c = 0; c < C; ++c)
        for (int w = 0; w < o.waves; ++w) {
          Wave wave;
          Vec<D> dir;
          do {
            for (int a = 0; a < D; ++a)
              dir[a] = G(rng);
          } while (!(dir.norm() > 1e-3));
          wave.k = k * dir.normalized();
          wave.phase = U(rng);
          wave.amplitude = amp;
          wave.component = c;
          waves_.push_back(wave);
        }
      amp *= o.persistence;
    }
  }

  [[nodiscard]] PotentialJet<D> potential(const Vec<D>& x) const {
    PotentialJet<D> j;
    for (const Wave& w : waves_) {
      const double arg = w.k.dot(x) + w.phase;
      const double s = std::sin(arg), c = std::cos(arg);
      j.value[w.component] += w.amplitude * s;
      j.gradient.row(w.component) += (w.amplitude * c) * w.k.transpose();
      j.hessian[static_cast<std::size_t>(w.component)] -= (w.amplitude * s) * (w.k * w.k.transpose());
    }
    return j;
  }

  [[nodiscard]] const CurlNoiseOptions& options() const { return opt_; }

private:
  struct Wave {
    Vec<D> k;
    double phase = 0.0, amplitude = 0.0;
    int component = 0;
  };
  CurlNoiseOptions opt_;
  std::vector<Wave> waves_;
};

} // namespace anydim
