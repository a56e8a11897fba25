#include "engine/runtime/duration_stats.h"

#include <algorithm>
#include <cmath>

namespace rir {
namespace {

constexpr double kMinSeconds = 1e-9;
constexpr int kBucketsPerDoubling = 32;
constexpr int kDoublings = 44;  // 1 ns * 2^44 ~ 1.8e4 s
constexpr int kBuckets = kBucketsPerDoubling * kDoublings;

// Geometric centre of bucket b, so the error is at most half a bucket.
double BucketValue(int b) {
  return kMinSeconds * std::exp2((b + 0.5) / kBucketsPerDoubling);
}

// Nearest rank of the p-th percentile among n values (1-based).
int64_t NearestRank(int percent, int64_t n) {
  return std::max<int64_t>((percent * n + 99) / 100, 1);
}

}  // namespace

int DurationStats::Bucket(double seconds) {
  if (seconds <= kMinSeconds) return 0;
  const int b = static_cast<int>(
      std::floor(std::log2(seconds / kMinSeconds) * kBucketsPerDoubling));
  return std::clamp(b, 0, kBuckets - 1);
}

void DurationStats::Add(double seconds) {
  seconds = std::max(seconds, 0.0);
  ++count_;
  total_s_ += seconds;
  max_s_ = std::max(max_s_, seconds);
  if (histogram_.empty()) {
    exact_.push_back(seconds);
    if (exact_.size() <= kExactSamples) return;
    // Overflow: move everything into the histogram and stop keeping samples.
    histogram_.assign(kBuckets, 0);
    for (double x : exact_) ++histogram_[Bucket(x)];
    std::vector<double>().swap(exact_);
    return;
  }
  ++histogram_[Bucket(seconds)];
}

double DurationStats::FromHistogram(int64_t rank) const {
  int64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += histogram_[b];
    if (seen >= rank) return std::min(BucketValue(b), max_s_);
  }
  return max_s_;
}

double DurationStats::Median() const {
  if (count_ == 0) return 0;
  if (histogram_.empty()) {
    std::vector<double> d = exact_;
    const size_t n = d.size();
    std::nth_element(d.begin(), d.begin() + n / 2, d.end());
    const double upper = d[n / 2];
    if (n % 2) return upper;
    const double lower = *std::max_element(d.begin(), d.begin() + n / 2);
    return 0.5 * (lower + upper);
  }
  return FromHistogram(NearestRank(50, count_));
}

double DurationStats::P95() const {
  if (count_ == 0) return 0;
  const int64_t rank = NearestRank(95, count_);
  if (histogram_.empty()) {
    std::vector<double> d = exact_;
    std::nth_element(d.begin(), d.begin() + (rank - 1), d.end());
    return d[rank - 1];
  }
  return FromHistogram(rank);
}

}  // namespace rir
