#include "components/evaluator/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace nextview::evaluator {
namespace {

// The normal distribution's 97.5% quantile.
constexpr double kNormal975 = 1.959964;
// Up to this many non-zero pairs the signed-rank test's p is exact (2^n sign patterns; the
// normal approximation above).
constexpr int kExactWilcoxonPairs = 30;

}  // namespace

double StudentT975(int dof) {
  static const double kTable[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                  2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                  2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return std::numeric_limits<double>::quiet_NaN();
  if (dof <= static_cast<int>(std::size(kTable))) return kTable[dof - 1];
  // Cornish-Fisher expansion about the normal quantile; within 1e-3 for dof > 30.
  const double z = kNormal975, g1 = (z * z * z + z) / 4.0, g2 = (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / 96.0;
  return z + g1 / dof + g2 / (static_cast<double>(dof) * dof);
}

MeanInterval Mean95(std::span<const double> values) {
  MeanInterval r;
  r.n = static_cast<int>(values.size());
  if (values.empty()) return r;
  r.mean = std::accumulate(values.begin(), values.end(), 0.0) / r.n;
  if (r.n < 2) return r;
  double ss = 0.0;
  for (double v : values) ss += (v - r.mean) * (v - r.mean);
  const double sd = std::sqrt(ss / (r.n - 1));
  r.half_width_95 = StudentT975(r.n - 1) * sd / std::sqrt(static_cast<double>(r.n));
  return r;
}

WilcoxonResult WilcoxonSignedRank(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) throw std::invalid_argument("WilcoxonSignedRank: samples of unequal length");
  // Differences on a 1e-9 grid: two sums of the same moves in another order differ in the
  // last bits, which is no difference (a zero, dropped) and no rank order (a tie).
  std::vector<double> d;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double difference = std::round((a[i] - b[i]) * 1e9) / 1e9;
    if (difference != 0.0) d.push_back(difference);
  }
  WilcoxonResult r;
  r.n = static_cast<int>(d.size());
  if (r.n == 0) return r;
  // Mid-ranks of |d|.
  std::vector<std::size_t> order(d.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return std::abs(d[i]) < std::abs(d[j]); });
  std::vector<double> rank(d.size());
  double tie_correction = 0.0;
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && std::abs(d[order[j + 1]]) == std::abs(d[order[i]])) ++j;
    const double mid = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = mid;
    const double t = static_cast<double>(j - i + 1);
    tie_correction += t * t * t - t;
    i = j + 1;
  }
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d[i] > 0) r.w_plus += rank[i];
  }
  const double n = r.n;
  const double mean = n * (n + 1) / 4.0;
  if (r.n <= kExactWilcoxonPairs) {
    // Exact null distribution of W+ over the 2^n sign patterns, on doubled ranks (integers).
    std::vector<int> doubled(d.size());
    int total = 0;
    for (std::size_t i = 0; i < d.size(); ++i) total += doubled[i] = static_cast<int>(std::lround(2.0 * rank[i]));
    std::vector<double> count(static_cast<std::size_t>(total) + 1, 0.0);
    count[0] = 1.0;
    int reach = 0;
    for (int v : doubled) {
      for (int s = reach; s >= 0; --s) count[static_cast<std::size_t>(s + v)] += count[static_cast<std::size_t>(s)];
      reach += v;
    }
    const double patterns = std::ldexp(1.0, r.n);
    const double observed = 2.0 * r.w_plus, centre = 2.0 * mean;
    const double distance = std::abs(observed - centre);
    double tail = 0.0;
    for (int s = 0; s <= total; ++s) {
      if (std::abs(s - centre) >= distance - 1e-9) tail += count[static_cast<std::size_t>(s)];
    }
    r.p_two_sided = std::min(1.0, tail / patterns);
    r.exact = true;
    return r;
  }
  const double variance = n * (n + 1) * (2 * n + 1) / 24.0 - tie_correction / 48.0;
  const double z = (std::abs(r.w_plus - mean) - 0.5) / std::sqrt(variance);
  r.p_two_sided = std::min(1.0, std::erfc(std::max(z, 0.0) / std::sqrt(2.0)));
  return r;
}

}  // namespace nextview::evaluator
