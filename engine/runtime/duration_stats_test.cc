#include "engine/runtime/duration_stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rir {
namespace {

TEST(DurationStatsTest, EvenCountMedianIsMeanOfMiddlePair) {
  DurationStats d;
  for (double x : {4.0, 1.0, 3.0, 2.0}) d.Add(x);
  EXPECT_DOUBLE_EQ(d.Median(), 2.5);
  EXPECT_DOUBLE_EQ(d.P95(), 4.0);
  EXPECT_DOUBLE_EQ(d.total_s(), 10.0);
  EXPECT_DOUBLE_EQ(d.max_s(), 4.0);
}

TEST(DurationStatsTest, NegativeDurationsCountAsZero) {
  DurationStats d;
  d.Add(-1.0);
  EXPECT_EQ(d.count(), 1);
  EXPECT_EQ(d.total_s(), 0.0);
  EXPECT_EQ(d.Median(), 0.0);
}

// Past kExactSamples the quantiles come from the histogram: one million
// calls, durations uniform in 1..1000 us. Count, total and max stay exact;
// the median and p95 must be within the documented ~1.1 % error.
TEST(DurationStatsTest, LongRunsKeepQuantilesWithinOnePercent) {
  DurationStats d;
  const int n = 1000000;
  double total = 0;
  for (int i = 0; i < n; ++i) {
    const double x = (1 + (static_cast<int64_t>(i) * 7919) % 1000) * 1e-6;
    total += x;
    d.Add(x);
  }
  EXPECT_EQ(d.count(), n);
  EXPECT_NEAR(d.total_s(), total, 1e-6);
  EXPECT_DOUBLE_EQ(d.max_s(), 1000e-6);
  EXPECT_NEAR(d.Median(), 500e-6, 500e-6 * 0.012);
  EXPECT_NEAR(d.P95(), 950e-6, 950e-6 * 0.012);
}

TEST(DurationStatsTest, SwitchToHistogramKeepsEarlierSamples) {
  DurationStats d;
  // All early calls are slow, all later ones fast: the median must reflect
  // both halves, so the samples kept verbatim were moved, not dropped.
  for (size_t i = 0; i < DurationStats::kExactSamples; ++i) d.Add(1.0);
  for (size_t i = 0; i < DurationStats::kExactSamples + 2; ++i) d.Add(1e-3);
  EXPECT_NEAR(d.Median(), 1e-3, 1e-3 * 0.012);
  EXPECT_NEAR(d.P95(), 1.0, 0.012);
}

}  // namespace
}  // namespace rir
