#pragma once
// Particle emitters (thesis §13.3: "the smoke particle counts steadily increase up to 4M"): a
// region that seeds particles at a rate (particles per unit time) every step, uniformly at random
// in the region, never inside a solid. One code path over D; deterministic for a seed.
#include <anydim/core/errors.hpp>
#include <anydim/grid/level_set_concepts.hpp>
#include <anydim/particles/tracing.hpp>

#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <type_traits>

namespace anydim {

template <int D>
requires GridDimension<D>
class ParticleEmitter {
public:
  /// Region: the box [lo, hi], optionally restricted to shape(x) <= 0 (any SignedDistance-like
  /// callable: negative inside the emitting region). rate: particles per unit time (>= 0).
  /// Throws input_error for an empty box, a negative or non-finite rate.
  ParticleEmitter(const Vec<D>& lo, const Vec<D>& hi, double rate, std::uint64_t seed = 1,
                  std::function<double(const Vec<D>&)> shape = {})
      : lo_(lo), hi_(hi), rate_(rate), shape_(std::move(shape)), rng_(seed) {
    for (int a = 0; a < D; ++a)
      if (!(lo[a] < hi[a]) || !std::isfinite(lo[a]) || !std::isfinite(hi[a]))
        raise<input_error>("ParticleEmitter: region is empty along axis ", a, " (", lo[a], " .. ", hi[a],
                           ")");
    if (!(rate >= 0.0) || !std::isfinite(rate))
      raise<input_error>("ParticleEmitter: rate ", rate, " is not >= 0");
  }

  /// Seeds round(rate * dt + carried fraction) particles; those inside `solid` (distance <= 0) or
  /// outside the shape are redrawn (at most 32 tries each, then dropped and counted in rejected()).
  /// Returns how many were added.
  template <class Solid = std::nullptr_t>
  std::int64_t emit(ParticleSet<D>& p, double dt, const Solid& solid = nullptr) {
    require_finite(dt, "ParticleEmitter::emit: dt");
    if (dt <= 0.0) return 0;
    carry_ += rate_ * dt;
    const auto n = static_cast<std::int64_t>(std::floor(carry_));
    carry_ -= static_cast<double>(n);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::int64_t added = 0;
    for (std::int64_t k = 0; k < n; ++k) {
      for (int tries = 0; tries < 32; ++tries) {
        Vec<D> x;
        for (int a = 0; a < D; ++a)
          x[a] = lo_[a] + U(rng_) * (hi_[a] - lo_[a]);
        if (shape_ && !(shape_(x) <= 0.0)) continue;
        if constexpr (!std::is_same_v<Solid, std::nullptr_t>) {
          if (solid.distance(x) <= 0.0) continue;
        }
        p.add(x);
        ++added;
        break;
      }
    }
    rejected_ += n - added;
    emitted_ += added;
    return added;
  }

  [[nodiscard]] double rate() const { return rate_; }
  void set_rate(double r) {
    if (!(r >= 0.0) || !std::isfinite(r)) raise<input_error>("ParticleEmitter: rate ", r, " is not >= 0");
    rate_ = r;
  }
  [[nodiscard]] std::int64_t emitted() const { return emitted_; }
  [[nodiscard]] std::int64_t rejected() const { return rejected_; }
  [[nodiscard]] const Vec<D>& lo() const { return lo_; }
  [[nodiscard]] const Vec<D>& hi() const { return hi_; }

private:
  Vec<D> lo_, hi_;
  double rate_;
  std::function<double(const Vec<D>&)> shape_;
  std::mt19937_64 rng_;
  double carry_ = 0.0;
  std::int64_t emitted_ = 0, rejected_ = 0;
};

} // namespace anydim
