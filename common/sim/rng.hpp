#pragma once
/// @file
/// Seeded random numbers whose sequence is fixed by this code alone (std:: distributions
/// differ between standard libraries, so they are not used for anything that is stored).

#include <cstdint>
#include <string_view>

namespace nextview::sim {

/// splitmix64 step: a good 64-bit mix, used to derive independent seeds.
std::uint64_t Mix64(std::uint64_t x);
/// A well-spread seed from two values (a seed and a step, an id): their hash combination,
/// mixed by the splitmix64 finaliser. Not symmetric in a and b.
std::uint64_t CombineSeeds(std::uint64_t a, std::uint64_t b);
/// A seed derived from a parent seed and a name (e.g. a class name), stable across runs.
std::uint64_t DeriveSeed(std::uint64_t seed, std::string_view name);

/// xoshiro256** generator. Not thread-safe; give each thread its own, seeded by DeriveSeed.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  std::uint64_t Next();
  /// Uniform in [0, 1).
  double Uniform();
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Uniform integer in [0, n). @pre n > 0.
  int Int(int n);
  /// Uniform integer in [lo, hi].
  int Int(int lo, int hi) { return lo + Int(hi - lo + 1); }
  bool Bernoulli(double p) { return Uniform() < p; }
  /// Standard normal (Box-Muller).
  double Normal();

 private:
  std::uint64_t s_[4];
};

}  // namespace nextview::sim
