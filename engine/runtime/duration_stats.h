#pragma once
// DurationStats: per-node call timings in bounded memory.
//
// A run of a paper-size place calls a node hundreds of thousands of times, so
// keeping every duration (8 bytes a call) grows without bound. DurationStats
// keeps the count, the total and the maximum exactly, the first
// kExactSamples durations verbatim (so short runs and tests get exact
// quantiles), and beyond that a log-bucketed histogram: 32 buckets per
// doubling from 1 ns to ~10^4 s, which bounds the relative error of a
// reported quantile by 2^(1/64) - 1, about 1.1 %.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rir {

class DurationStats {
 public:
  static constexpr size_t kExactSamples = 4096;

  // Records one call of `seconds` (negative values count as 0).
  void Add(double seconds);

  int64_t count() const { return count_; }
  double total_s() const { return total_s_; }
  double max_s() const { return max_s_; }
  // Median (mean of the two middle values for an even count) and the
  // nearest-rank 95th percentile; 0 when empty. Exact while count() <=
  // kExactSamples, otherwise within the histogram's relative error.
  double Median() const;
  double P95() const;

 private:
  // The value of nearest rank `rank` (1-based) from the histogram.
  double FromHistogram(int64_t rank) const;
  static int Bucket(double seconds);

  int64_t count_ = 0;
  double total_s_ = 0;
  double max_s_ = 0;
  std::vector<double> exact_;       // until count_ passes kExactSamples
  std::vector<int64_t> histogram_;  // filled once exact_ overflows
};

}  // namespace rir
