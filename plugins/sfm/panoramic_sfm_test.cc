#include "plugins/sfm/panoramic_sfm.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "engine/vision/dataset.h"
#include "engine/vision/trajectory_metrics.h"
#include "plugins/sfm/keypoints.h"

namespace rir::sfm {
namespace {

std::string RealData(const std::string& name) {
  const char* data = std::getenv("RIR_DATA_DIR");
  return data ? std::string(data) + "/" + name : "";
}

// Reads every frame, extracts keypoints, keeps the ground truth.
struct Loaded {
  Rig rig;
  std::vector<FrameKeypoints> keypoints;
  Trajectory truth;
};
Loaded Load(const std::string& path) {
  Loaded out;
  auto reader = OpenDataset(path, {});
  EXPECT_TRUE(reader.ok()) << reader.status();
  if (!reader.ok()) return out;
  out.rig = (*reader)->rig();
  for (int64_t i = 0; i < (*reader)->num_frames(); ++i) {
    auto frame = (*reader)->ReadFrame(i);
    EXPECT_TRUE(frame.ok()) << frame.status();
    auto k = ExtractFrameKeypoints(out.rig, *frame, {});
    EXPECT_TRUE(k.ok()) << k.status();
    out.keypoints.push_back(std::move(*k));
    if (frame->world_from_base) {
      out.truth.entries.push_back(
          {frame->timestamp_s, *frame->world_from_base});
    }
  }
  return out;
}

Trajectory Estimated(const SfmResult& r, const std::vector<FrameKeypoints>& k) {
  Trajectory t;
  for (size_t n = 0; n < r.world_from_base.size(); ++n) {
    if (r.world_from_base[n]) {
      t.entries.push_back({k[n].timestamp_s, *r.world_from_base[n]});
    }
  }
  return t;
}

TEST(PanoramicSfmTest, DefaultOptionsAreValid) {
  EXPECT_TRUE(SfmOptions().Check().ok());
}

TEST(PanoramicSfmTest, HandheldSevenScenesUnderLooseAteBound) {
  const std::string path = RealData("7scenes-redkitchen-a");
  if (path.empty() || !std::filesystem::exists(path)) {
    GTEST_SKIP() << "real data not found (RIR_DATA_DIR=" << path << ")";
  }
  Loaded data = Load(path);
  ASSERT_EQ(data.keypoints.size(), 50u);
  SfmOptions options;
  options.planar = false;
  auto result = RunPanoramicSfm(data.rig, data.keypoints, options);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->num_flagged(), 0) << result->ReportJson();
  auto ate = ComputeAte(data.truth, Estimated(*result, data.keypoints));
  ASSERT_TRUE(ate.ok()) << ate.status();
  std::cout << "7-Scenes redkitchen-a ATE RMSE " << ate->rmse_m * 100
            << " cm over " << ate->num_pairs << " frames\n";
  // Loose bound for CI; the benchmark holds the 0.4 cm goal.
  EXPECT_LT(ate->rmse_m, 0.01);
}

TEST(PanoramicSfmTest, HardInputIsFlaggedNotGuessed) {
  const std::string path = RealData("7scenes-redkitchen-a");
  if (path.empty() || !std::filesystem::exists(path)) {
    GTEST_SKIP() << "real data not found (RIR_DATA_DIR=" << path << ")";
  }
  Loaded data = Load(path);
  ASSERT_EQ(data.keypoints.size(), 50u);
  // Frames 10-11 stand for frames without depth, 20-24 for a textureless
  // wall or a blocked camera: no keypoints survive either way. 20-24 is
  // also a gap longer than max_back_frames, so frames 25+ can only be
  // placed again through loop closure.
  for (int n : {10, 11, 20, 21, 22, 23, 24}) {
    data.keypoints[n].images[0] = LiftedFeatures();
    data.keypoints[n].colors[0].clear();
  }
  SfmOptions options;
  options.planar = false;
  auto result = RunPanoramicSfm(data.rig, data.keypoints, options);
  ASSERT_TRUE(result.ok()) << result.status();
  for (int n : {10, 11, 20, 21, 22, 23, 24}) {
    EXPECT_FALSE(result->world_from_base[n].has_value()) << "frame " << n;
    EXPECT_FALSE(result->flag_reason[n].empty());
  }
  // Every frame that is placed is placed well: after the gap the loop
  // closure links the sequence again rather than guessing.
  auto ate = ComputeAte(data.truth, Estimated(*result, data.keypoints));
  ASSERT_TRUE(ate.ok()) << ate.status();
  EXPECT_LT(ate->max_m, 0.03);
  EXPECT_GE(ate->num_pairs, 40u);
}

}  // namespace
}  // namespace rir::sfm
