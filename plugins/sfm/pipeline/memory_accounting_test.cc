#include "plugins/sfm/pipeline/memory_accounting.h"

#include <gtest/gtest.h>

#include <cstring>

namespace rir::sfm {
namespace {

// A frame with known contents: what the accounting must find in it.
FrameKeypoints MakeFrame(int keypoints, int reserved) {
  FrameKeypoints f;
  f.images.resize(2);
  f.colors.resize(2);
  f.coarse_depth.resize(2);
  LiftedFeatures& image = f.images[0];
  image.points_camera.reserve(reserved);
  image.points_camera.assign(keypoints, Eigen::Vector3d(1, 2, 3));
  image.keypoints.assign(keypoints, cv::KeyPoint(1, 2, 3));
  image.descriptors = cv::Mat(keypoints, 128, CV_8U, cv::Scalar(7));
  f.colors[0].assign(keypoints, cv::Vec3b(1, 2, 3));
  f.coarse_depth[0].min_med_max = cv::Mat(30, 40, CV_32FC3, cv::Scalar(1));
  f.coarse_depth[0].cell_px = 16;
  f.store_ids = {-1, -1};
  return f;
}

TEST(MemoryAccountingTest, CountsEveryComponentByItsAllocation) {
  const FrameKeypoints f = MakeFrame(100, 100);
  const HeldBytes b = AccountFrame(f);
  // Each block is at least what was asked for and at most a chunk more.
  EXPECT_GE(b.points, 100 * 24);
  EXPECT_LE(b.points, 100 * 24 + 32);
  EXPECT_GE(b.keypoints, 100 * static_cast<int64_t>(sizeof(cv::KeyPoint)));
  EXPECT_GE(b.descriptors, 100 * 128);
  EXPECT_LE(b.descriptors, 100 * 128 + 256);
  EXPECT_GE(b.colors, 300);
  EXPECT_GE(b.coarse_depth, 30 * 40 * 12);
  EXPECT_LE(b.coarse_depth, 30 * 40 * 12 + 256);
  EXPECT_GE(b.store_ids, 16);
  EXPECT_GE(b.objects, static_cast<int64_t>(sizeof(FrameKeypoints) +
                                            2 * sizeof(LiftedFeatures)));
  EXPECT_EQ(b.strings, 0);
  EXPECT_EQ(b.total(), b.objects + b.points + b.colors + b.coarse_depth +
                           b.keypoints + b.descriptors + b.store_ids);
}

TEST(MemoryAccountingTest, SeesUnusedCapacityAndSharedParents) {
  // Reserved but unused capacity is held: 1000 reserved, 10 used.
  const HeldBytes slack = AccountFrame(MakeFrame(10, 1000));
  EXPECT_GE(slack.points, 1000 * 24);
  // A row subset keeps its whole parent matrix alive.
  LiftedFeatures f;
  const cv::Mat parent(1000, 128, CV_8U, cv::Scalar(1));
  f.descriptors = parent.rowRange(0, 10);
  EXPECT_GE(AccountFeatures(f).descriptors, 1000 * 128);
}

TEST(MemoryAccountingTest, StringsInlineOrOnTheHeap) {
  EXPECT_EQ(StringHeapBytes("short"), 0);
  const std::string longer(200, 'x');
  EXPECT_GE(StringHeapBytes(longer), 201);
  std::vector<PairRecord> pairs(3);
  pairs[1].failure = longer;
  pairs[2].rig.failure = longer;
  const HeldBytes b = AccountPairs(pairs);
  EXPECT_EQ(b.objects, static_cast<int64_t>(3 * sizeof(PairRecord)));
  EXPECT_GE(b.strings, 2 * 201);
  EXPECT_LE(b.strings, 2 * (201 + 32));
}

TEST(MemoryAccountingTest, HeapFiguresFollowAnAllocation) {
  const HeapFigures before = MeasureHeap();
  ASSERT_GT(before.rss_bytes, 0);
  if (before.heap_in_use_bytes < 0) GTEST_SKIP() << "no mallinfo2 here";
  // 64 MiB, touched so that it is resident.
  std::vector<char> block(64 << 20);
  std::memset(block.data(), 1, block.size());
  const HeapFigures after = MeasureHeap();
  EXPECT_GE(after.heap_in_use_bytes - before.heap_in_use_bytes, 64 << 20);
  EXPECT_GE(after.rss_bytes - before.rss_bytes, 60 << 20);
  EXPECT_EQ(block[12345], 1);
}

}  // namespace
}  // namespace rir::sfm
