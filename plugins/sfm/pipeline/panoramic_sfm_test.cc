#include "plugins/sfm/pipeline/panoramic_sfm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>

#include "engine/vision/io/dataset.h"
#include "engine/vision/metrics/trajectory_metrics.h"
#include "plugins/sfm/pipeline/keypoints.h"

namespace rir::sfm {
namespace {

std::string RealData(const std::string& name) {
  const char* data = std::getenv("RIR_DATA_DIR");
  return data ? std::string(data) + "/" + name : "";
}

// The frames of a dataset, read once per test binary (SIFT of 50 frames is
// most of the cost of these tests).
struct Loaded {
  Rig rig;
  std::vector<RigFrame> frames;
  Trajectory truth;
};
const Loaded& SevenScenes() {
  static const Loaded* loaded = [] {
    auto* out = new Loaded;
    auto reader = OpenDataset(RealData("7scenes-redkitchen-a"), {});
    EXPECT_TRUE(reader.ok()) << reader.status();
    if (!reader.ok()) return out;
    out->rig = (*reader)->rig();
    for (int64_t i = 0; i < (*reader)->num_frames(); ++i) {
      auto frame = (*reader)->ReadFrame(i);
      EXPECT_TRUE(frame.ok()) << frame.status();
      if (!frame.ok()) break;
      if (frame->world_from_base) {
        out->truth.entries.push_back(
            {frame->timestamp_s, *frame->world_from_base});
      }
      out->frames.push_back(std::move(*frame));
    }
    return out;
  }();
  return *loaded;
}

bool HaveSevenScenes() {
  const std::string path = RealData("7scenes-redkitchen-a");
  return !path.empty() && std::filesystem::exists(path);
}

// Keypoints of every frame after `edit` changed its images (an edit may
// blank depth, paint colour white, ...): the real extraction path.
std::vector<FrameKeypoints> Extract(
    const Rig& rig, const std::vector<RigFrame>& frames,
    const std::function<void(int, RigFrame*)>& edit = {}) {
  std::vector<FrameKeypoints> out;
  for (size_t n = 0; n < frames.size(); ++n) {
    RigFrame f = frames[n];
    for (RgbdImage& image : f.images) {
      image.color = image.color.clone();
      image.depth = image.depth.clone();
    }
    if (edit) edit(static_cast<int>(n), &f);
    auto k = ExtractFrameKeypoints(rig, f, {});
    EXPECT_TRUE(k.ok()) << k.status();
    if (k.ok()) out.push_back(std::move(*k));
  }
  return out;
}

const std::vector<FrameKeypoints>& SevenScenesKeypoints() {
  static const auto* k = new std::vector<FrameKeypoints>(
      Extract(SevenScenes().rig, SevenScenes().frames));
  return *k;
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

SfmOptions Handheld() {
  SfmOptions options;
  options.planar = false;
  return options;
}

TEST(PanoramicSfmTest, DefaultOptionsAreValid) {
  EXPECT_TRUE(SfmOptions().Check().ok());
  SfmOptions bad;
  bad.neighbour_candidates = -1;
  EXPECT_NE(bad.Check().message().find("neighbour_candidates"),
            std::string::npos);
}

TEST(PanoramicSfmTest, HandheldSevenScenesUnderLooseAteBound) {
  if (!HaveSevenScenes()) GTEST_SKIP() << "real data not found (RIR_DATA_DIR)";
  const auto& keypoints = SevenScenesKeypoints();
  ASSERT_EQ(keypoints.size(), 50u);
  SfmOptions options = Handheld();
  const std::string debug_dir = ::testing::TempDir() + "/sfm_debug_dir_test";
  std::filesystem::remove_all(debug_dir);
  options.debug_dir = debug_dir;
  std::vector<std::string> stages;
  options.on_stage = [&](const std::string& s) { stages.push_back(s); };
  auto result = RunPanoramicSfm(SevenScenes().rig, keypoints, options);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->num_flagged(), 0) << result->ReportJson();
  auto ate = ComputeAte(SevenScenes().truth, Estimated(*result, keypoints));
  ASSERT_TRUE(ate.ok()) << ate.status();
  std::cout << "7-Scenes redkitchen-a ATE RMSE " << ate->rmse_m * 100
            << " cm over " << ate->num_pairs << " frames\n";
  // Bound for CI: measured 0.359 cm (registered and undistorted 7-Scenes
  // colour, k1 = -0.2; bilinear lifting, anisotropic pairwise refinement),
  // plus ~20 %; the benchmark holds the 0.4 cm goal. Without the colour
  // undistortion it was 0.510 cm, which this bound fails.
  EXPECT_LT(ate->rmse_m, 0.0043);
  // The report counts why pairs failed and the cross-camera pairs.
  const auto report = nlohmann::json::parse(result->ReportJson());
  EXPECT_TRUE(report.contains("pair_failures"));
  EXPECT_GT(report["pairs"]["consecutive_accepted"].get<int>(), 49);

  // The stages were announced, and debug_dir holds their trajectories and
  // the pairs as they stood before the pose graph: the same aligned pairs
  // as the final report, each accepted then if it is accepted at the end.
  ASSERT_FALSE(stages.empty());
  EXPECT_EQ(stages.front(), "vocabulary and bag of words of 50 frames");
  EXPECT_EQ(stages.back(), "flagging frames");
  for (const char* f :
       {"chain_0.txt", "pose_graph_0.txt", "adjusted_0.txt", "pairs_0.json"}) {
    EXPECT_TRUE(std::filesystem::exists(debug_dir + "/" + f)) << f;
  }
  std::ifstream in(debug_dir + "/pairs_0.json");
  const auto before = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(before.is_discarded());
  const auto& early = before["aligned_pairs"];
  const auto& late = report["aligned_pairs"];
  ASSERT_EQ(early.size(), late.size());
  for (size_t i = 0; i < late.size(); ++i) {
    EXPECT_EQ(early[i]["frame_a"], late[i]["frame_a"]) << i;
    EXPECT_EQ(early[i]["stamp_b_s"], late[i]["stamp_b_s"]) << i;
    if (late[i]["accepted"].get<bool>()) EXPECT_TRUE(early[i]["accepted"]) << i;
  }
  std::filesystem::remove_all(debug_dir);
}

// Segment linking: the same sequence solved in three segments of 20 frames
// (each adjusted alone, linked to the one before through a boundary
// alignment, then all adjusted together) gives the unsplit trajectory:
// within 2 mm / 0.1 deg when the global adjustment uses every kept match
// (global_matches_per_pair = 0), within 8 mm / 0.25 deg with the default
// cap of 15 per pair that bounds its memory on long sequences (measured:
// 4.9 mm / 0.14 deg at worst on these segments of only 20 frames, each
// joined to the next by a few frames); both agree with the ground truth.
TEST(PanoramicSfmTest, SegmentsGiveTheUnsplitTrajectory) {
  if (!HaveSevenScenes()) GTEST_SKIP() << "real data not found (RIR_DATA_DIR)";
  const auto& keypoints = SevenScenesKeypoints();
  auto whole = RunPanoramicSfm(SevenScenes().rig, keypoints, Handheld());
  ASSERT_TRUE(whole.ok()) << whole.status();
  EXPECT_TRUE(whole->segment_summaries.empty());
  struct Case {
    int global_matches_per_pair;
    double max_m, max_deg;
  };
  for (const Case& c : {Case{0, 0.002, 0.1}, Case{15, 0.008, 0.25}}) {
    SCOPED_TRACE("global_matches_per_pair " +
                 std::to_string(c.global_matches_per_pair));
    SfmOptions split = Handheld();
    split.segment_frames = 20;
    split.global_matches_per_pair = c.global_matches_per_pair;
    auto parts = RunPanoramicSfm(SevenScenes().rig, keypoints, split);
    ASSERT_TRUE(parts.ok()) << parts.status();
    EXPECT_EQ(parts->segment_summaries.size(), 3u);
    ASSERT_EQ(parts->world_from_base.size(), whole->world_from_base.size());
    double worst_m = 0, worst_deg = 0;
    for (size_t n = 0; n < whole->world_from_base.size(); ++n) {
      ASSERT_TRUE(whole->world_from_base[n] && parts->world_from_base[n]) << n;
      const Rigid3d d =
          whole->world_from_base[n]->Inverse() * *parts->world_from_base[n];
      worst_m = std::max(worst_m, d.translation.norm());
      worst_deg =
          std::max(worst_deg, RotationDistanceDeg(*whole->world_from_base[n],
                                                  *parts->world_from_base[n]));
    }
    EXPECT_LT(worst_m, c.max_m);
    EXPECT_LT(worst_deg, c.max_deg);
    // The capped global adjustment has fewer residuals than the segments'.
    if (c.global_matches_per_pair > 0) {
      int segment_matches = 0;
      for (const BundleSummary& s : parts->segment_summaries) {
        segment_matches += s.num_matches;
      }
      EXPECT_LT(parts->global_summary.num_matches, segment_matches / 3);
    }
    auto ate = ComputeAte(SevenScenes().truth, Estimated(*parts, keypoints));
    ASSERT_TRUE(ate.ok()) << ate.status();
    std::cout << "segments of 20, global_matches_per_pair "
              << c.global_matches_per_pair << ": worst " << worst_m * 1000
              << " mm / " << worst_deg << " deg from unsplit, ATE "
              << ate->rmse_m * 100 << " cm\n";
    EXPECT_LT(ate->rmse_m, 0.007);
  }
}

// Hard input through the real keypoint extraction: frames 10-11 without
// depth, frames 20-24 a textureless white wall (a gap longer than
// max_back_frames, so frames 25+ can only be re-placed by loop closure).
TEST(PanoramicSfmTest, HardInputIsFlaggedNotGuessed) {
  if (!HaveSevenScenes()) GTEST_SKIP() << "real data not found (RIR_DATA_DIR)";
  const std::vector<int> bad = {10, 11, 20, 21, 22, 23, 24};
  const auto keypoints =
      Extract(SevenScenes().rig, SevenScenes().frames, [](int n, RigFrame* f) {
        if (n == 10 || n == 11) f->images[0].depth.setTo(0);
        if (n >= 20 && n <= 24) f->images[0].color.setTo(cv::Scalar::all(255));
      });
  ASSERT_EQ(keypoints.size(), 50u);
  for (int n : bad) EXPECT_TRUE(keypoints[n].images[0].points_camera.empty());
  auto result = RunPanoramicSfm(SevenScenes().rig, keypoints, Handheld());
  ASSERT_TRUE(result.ok()) << result.status();
  for (int n : bad) {
    EXPECT_FALSE(result->world_from_base[n].has_value()) << "frame " << n;
    EXPECT_FALSE(result->flag_reason[n].empty());
  }
  // Every frame that is placed is placed well: after the gap the loop
  // closure links the sequence again rather than guessing.
  auto ate = ComputeAte(SevenScenes().truth, Estimated(*result, keypoints));
  ASSERT_TRUE(ate.ok()) << ate.status();
  EXPECT_LT(ate->max_m, 0.03);
  EXPECT_EQ(ate->num_pairs, 50u - bad.size());
}

// A camera blocked for a stretch: a two-camera rig whose second camera is a
// copy of the first (same mount) and is covered (black, no depth) for
// frames 5-34. The first camera carries those frames; nothing is flagged.
// Then both are blocked for frames 40-41: those two are flagged.
TEST(PanoramicSfmTest, BlockedCameraIsCarriedByTheOthers) {
  if (!HaveSevenScenes()) GTEST_SKIP() << "real data not found (RIR_DATA_DIR)";
  Rig rig = SevenScenes().rig;
  rig.cameras.push_back(rig.cameras[0]);
  rig.cameras[1].name = "copy";
  std::vector<RigFrame> frames = SevenScenes().frames;
  for (RigFrame& f : frames) f.images.push_back(f.images[0]);
  auto block = [](RgbdImage* image) {
    image->color.setTo(0);
    image->depth.setTo(0);
  };
  const auto keypoints = Extract(rig, frames, [&](int n, RigFrame* f) {
    if (n >= 5 && n <= 34) block(&f->images[1]);
    if (n == 40 || n == 41) {
      block(&f->images[0]);
      block(&f->images[1]);
    }
  });
  auto result = RunPanoramicSfm(rig, keypoints, Handheld());
  ASSERT_TRUE(result.ok()) << result.status();
  for (int n = 0; n < 50; ++n) {
    EXPECT_EQ(result->world_from_base[n].has_value(), n != 40 && n != 41)
        << "frame " << n << ": " << result->flag_reason[n];
  }
  auto ate = ComputeAte(SevenScenes().truth, Estimated(*result, keypoints));
  ASSERT_TRUE(ate.ok()) << ate.status();
  EXPECT_LT(ate->rmse_m, 0.01);
}

}  // namespace
}  // namespace rir::sfm
