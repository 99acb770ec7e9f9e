#pragma once

#include <cmath>
#include <cstdint>

namespace micropolar::particles
{
  /**
   * Counter-based random numbers: the k-th number of pair (i, j) at step n
   * is a pure function of (seed, n, i, j, k), so a run is the same for any
   * number of threads and any order in which pairs are visited. The mixing
   * is SplitMix64's finalizer applied to a combination of the counters;
   * normal numbers come from Box-Muller on two such uniforms.
   */
  class CounterRandom
  {
  public:
    explicit CounterRandom(const std::uint64_t seed)
        : seed(seed)
    {
    }

    static std::uint64_t mix(std::uint64_t z)
    {
      z += 0x9e3779b97f4a7c15ULL;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      return z ^ (z >> 31);
    }

    /// A uniform number in (0, 1) for the counters.
    double uniform(const std::uint64_t step,
                   const std::uint64_t first,
                   const std::uint64_t second,
                   const std::uint64_t k) const
    {
      std::uint64_t z = mix(seed ^ mix(step));
      z               = mix(z ^ first);
      z               = mix(z ^ (second * 0x2545f4914f6cdd1dULL));
      z               = mix(z ^ k);
      return (double(z >> 11) + 0.5) * (1.0 / 9007199254740992.0);
    }

    /// A standard normal number for the counters (k and k + 2^32 are used).
    double normal(const std::uint64_t step,
                  const std::uint64_t first,
                  const std::uint64_t second,
                  const std::uint64_t k) const
    {
      const double u1 = uniform(step, first, second, 2 * k);
      const double u2 = uniform(step, first, second, 2 * k + 1);
      return std::sqrt(-2. * std::log(u1)) * std::cos(6.283185307179586 * u2);
    }

    /// The key of pair (first, second) at a step: one per pair and step.
    std::uint64_t
    pair_key(const std::uint64_t step, const std::uint64_t first, const std::uint64_t second) const
    {
      return mix(mix(mix(seed ^ mix(step)) ^ first) ^ (second * 0x2545f4914f6cdd1dULL));
    }

    /**
     * The k-th number of a pair key, uniform with zero mean and unit
     * variance: sqrt(3) (2u - 1). The Wiener increments of the pair force
     * need only their mean and variance (the sum over many steps is
     * Gaussian); uniform numbers cost one mixing each.
     */
    static double centred(const std::uint64_t key, const std::uint64_t k)
    {
      const std::uint64_t z = mix(key + (k + 1) * 0x9e3779b97f4a7c15ULL);
      return 1.7320508075688772 *
             (2. * ((double(z >> 11) + 0.5) * (1.0 / 9007199254740992.0)) - 1.);
    }

  private:
    std::uint64_t seed;
  };
} // namespace micropolar::particles
