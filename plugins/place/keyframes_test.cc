// Keyframe selection, storage and the overlap index on the box room
// (box_room.h): known walls seen from known poses.

#include "engine/vision/place/keyframes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "engine/vision/place/keyframe_index.h"
#include "plugins/place/box_room.h"

namespace rir::place {
namespace {

using testing::BoxRoom;
using testing::Looking;
using testing::RenderFrame;
using testing::TestRig;
using testing::ViewsOf;
namespace fs = std::filesystem;

// 160 x 120 at 3 m: a pixel covers 2.5 cm, so 10 cm voxels hold points.
KeyframeSelectionOptions CoarseOptions() {
  KeyframeSelectionOptions o;
  o.voxel_size_m = 0.1;
  o.min_points = 2;
  o.pixel_stride = 1;
  o.coverage_target = 1.0;
  return o;
}

class KeyframesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rig_ = TestRig();
    // Ticks 0..3 look at the four walls; tick 4 repeats tick 0's view: it
    // adds no voxel.
    const std::vector<Eigen::Vector3d> targets = {
        {3, 0, 1.5}, {0, 3, 1.5}, {-3, 0, 1.5}, {0, -3, 1.5}, {3, 0, 1.5}};
    for (size_t i = 0; i < targets.size(); ++i) {
      frames_.push_back(RenderFrame(BoxRoom(), rig_, Looking(targets[i]),
                                    static_cast<int64_t>(i)));
    }
    dir_ = fs::temp_directory_path() /
           ("rir_keyframes_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The selection over all frames written to dir_.
  void WriteSelection() {
    const FrameViews views = ViewsOf(rig_, frames_);
    StatusOr<KeyframeSelection> sel = SelectKeyframes(views, CoarseOptions());
    ASSERT_TRUE(sel.ok()) << sel.status();
    ASSERT_TRUE(WriteKeyframes(dir_.string(), views, *sel, nullptr,
                               CoarseOptions(), "test", false)
                    .ok());
  }

  Rig rig_;
  std::vector<RigFrame> frames_;
  fs::path dir_;
};

TEST_F(KeyframesTest, PicksEachWallOnceAndNotTheRepeatedView) {
  const FrameViews views = ViewsOf(rig_, frames_);
  StatusOr<KeyframeSelection> sel = SelectKeyframes(views, CoarseOptions());
  ASSERT_TRUE(sel.ok()) << sel.status();
  std::vector<int64_t> ticks = sel->ticks;
  std::sort(ticks.begin(), ticks.end());
  EXPECT_EQ(ticks, (std::vector<int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(sel->candidate_frames, 5);
  EXPECT_DOUBLE_EQ(sel->coverage(), 1.0);
  // Gains only shrink: the covered count grows by less each pick.
  for (size_t i = 2; i < sel->covered_after.size(); ++i) {
    EXPECT_LE(
        sel->covered_after[i] - sel->covered_after[i - 1],
        sel->covered_after[i - 1] - (i >= 2 ? sel->covered_after[i - 2] : 0));
  }
}

TEST_F(KeyframesTest, StopsAtTheCoverageTargetOrTheMaximum) {
  const FrameViews views = ViewsOf(rig_, frames_);
  KeyframeSelectionOptions o = CoarseOptions();
  o.max_keyframes = 2;
  StatusOr<KeyframeSelection> two = SelectKeyframes(views, o);
  ASSERT_TRUE(two.ok()) << two.status();
  EXPECT_EQ(two->frames.size(), 2u);
  EXPECT_LT(two->coverage(), 0.6);  // two of four similar walls
  o.max_keyframes = 0;
  o.coverage_target = 0.5;
  StatusOr<KeyframeSelection> half = SelectKeyframes(views, o);
  ASSERT_TRUE(half.ok()) << half.status();
  EXPECT_GE(half->coverage(), 0.5);
  EXPECT_LT(half->frames.size(), 4u);
}

TEST_F(KeyframesTest, StoreAndLoadRoundTrip) {
  const FrameViews views = ViewsOf(rig_, frames_);
  StatusOr<KeyframeSelection> sel = SelectKeyframes(views, CoarseOptions());
  ASSERT_TRUE(sel.ok()) << sel.status();
  StatusOr<KeyframeWriteStats> stats = WriteKeyframes(
      dir_.string(), views, *sel, nullptr, CoarseOptions(), "test", false);
  ASSERT_TRUE(stats.ok()) << stats.status();
  EXPECT_EQ(stats->images, 4);
  EXPECT_EQ(stats->labelled_images, 4);
  StatusOr<KeyframeSet> set = LoadKeyframes(dir_.string());
  ASSERT_TRUE(set.ok()) << set.status();
  ASSERT_EQ(set->frames.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    const Keyframe& f = set->frames[k];
    EXPECT_EQ(f.tick, static_cast<int64_t>(k));
    EXPECT_EQ(f.training_tick, static_cast<int64_t>(k));  // in tick order
    const RigFrame& truth = frames_[f.training_tick];
    EXPECT_LT(
        (f.world_from_base.translation - truth.world_from_base->translation)
            .norm(),
        1e-6);
    EXPECT_LT(RotationDistanceDeg(f.world_from_base, *truth.world_from_base),
              1e-3);
    StatusOr<std::shared_ptr<const KeyframeImages>> images = set->Images(k);
    ASSERT_TRUE(images.ok()) << images.status();
    ASSERT_EQ((*images)->labels.size(), 1u);
    EXPECT_EQ(cv::countNonZero((*images)->labels[0] != truth.labels[0]->ids),
              0);
    // Depth is stored in mm.
    cv::Mat diff = cv::abs((*images)->images[0].depth - truth.images[0].depth);
    double max_diff = 0;
    cv::minMaxLoc(diff, nullptr, &max_diff);
    EXPECT_LE(max_diff, 0.0006);
  }
  EXPECT_EQ(set->summary.keyframes, 4);
  EXPECT_EQ(set->summary.labelled_images, 4);
  EXPECT_EQ(set->summary.made_by, "test");
  StatusOr<KeyframeSummary> summary = ReadKeyframeSummary(dir_.string());
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->images, 4);
  EXPECT_EQ(summary->candidate_frames, 5);
  EXPECT_DOUBLE_EQ(summary->coverage, 1.0);
}

// With a budget of one keyframe, the set reads the others again on demand:
// the same pixels as a set that keeps them all, `prepare` applied to each.
TEST_F(KeyframesTest, ReadsImagesOnDemandWithinTheBudget) {
  WriteSelection();
  StatusOr<KeyframeSet> all = LoadKeyframes(dir_.string());
  ASSERT_TRUE(all.ok()) << all.status();
  KeyframeLoadOptions small;
  small.cache_mb = 0.1;  // less than one keyframe: holds the latest only
  int prepared = 0;
  small.prepare = [&prepared](KeyframeImages* k) {
    ++prepared;
    k->images[0].depth += 1.0f;
  };
  StatusOr<KeyframeSet> some = LoadKeyframes(dir_.string(), small);
  ASSERT_TRUE(some.ok()) << some.status();
  EXPECT_EQ(some->summary.labelled_images, 4);
  for (int round = 0; round < 2; ++round) {
    for (size_t k = 0; k < 4; ++k) {
      StatusOr<std::shared_ptr<const KeyframeImages>> a = all->Images(k);
      StatusOr<std::shared_ptr<const KeyframeImages>> b = some->Images(k);
      ASSERT_TRUE(a.ok() && b.ok());
      cv::Mat diff;
      cv::absdiff((*a)->images[0].depth + 1.0f, (*b)->images[0].depth, diff);
      double max_diff = 0;
      cv::minMaxLoc(diff, nullptr, &max_diff);
      EXPECT_LT(max_diff, 1e-6);
      EXPECT_EQ(cv::countNonZero((*a)->labels[0] != (*b)->labels[0]), 0);
    }
  }
  const KeyframeCacheStats s = some->cache->stats();
  EXPECT_EQ(s.frames, 1u);
  // The load's pass, then every request but perhaps the first (the load
  // leaves the last keyframe it read, which its threads decide).
  EXPECT_GE(s.reads, 4 + 7);
  EXPECT_LE(s.reads, 4 + 8);
  EXPECT_EQ(prepared, s.reads);
  EXPECT_EQ(all->cache->stats().reads, 4);  // read once, kept
}

TEST_F(KeyframesTest, LoadNamesTheMissingOrCorruptFile) {
  WriteSelection();
  const std::string yaml = (dir_ / "keyframes.yaml").string();
  std::string text;
  {
    std::ifstream in(yaml);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  // Another version.
  std::string v2 = text;
  v2.replace(v2.find("version: 1"), 10, "version: 2");
  std::ofstream(yaml) << v2;
  Status s = LoadKeyframes(dir_.string()).status();
  EXPECT_NE(s.message().find("keyframes.yaml"), std::string::npos) << s;
  EXPECT_NE(s.message().find("version 2"), std::string::npos) << s;
  // Missing.
  fs::remove(yaml);
  s = LoadKeyframes(dir_.string()).status();
  EXPECT_EQ(s.code(), StatusCode::kNotFound) << s;
  EXPECT_NE(s.message().find("keyframes.yaml"), std::string::npos) << s;
  std::ofstream(yaml) << text;
  ASSERT_TRUE(LoadKeyframes(dir_.string()).ok());
  // A truncated depth image.
  const fs::path depth = dir_ / "cam0" / "depth" / "000002.png";
  const auto size = fs::file_size(depth);
  fs::resize_file(depth, size / 2);
  s = LoadKeyframes(dir_.string()).status();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("000002.png"), std::string::npos) << s;
  // A missing colour image.
  fs::remove(dir_ / "cam0" / "color" / "000001.png");
  s = LoadKeyframes(dir_.string()).status();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("000001.png"), std::string::npos) << s;
}

// The index on the four wall keyframes, queried from other poses.
TEST_F(KeyframesTest, IndexReturnsTheKeyframesSeeingTheSameWall) {
  KeyframeSet set;
  set.rig = rig_;
  for (int i = 0; i < 4; ++i) {
    Keyframe k;
    k.tick = i;
    k.training_tick = i;
    k.world_from_base = *frames_[i].world_from_base;
    k.pixels.images = frames_[i].images;
    set.frames.push_back(k);
  }
  StatusOr<KeyframeIndex> index = KeyframeIndex::Build(set);
  ASSERT_TRUE(index.ok()) << index.status();
  EXPECT_EQ(index->num_images(), 4u);
  // From 1 m closer to the +x wall, looking at it: keyframe 0 (the +x wall)
  // shares voxels; keyframe 2 (the -x wall, behind) does not.
  const Camera& cam = rig_.cameras[0];
  const Rigid3d near_x =
      annotation::testing::LookAt({1, 0.5, 1.5}, {3, 0.5, 1.5});
  std::vector<KeyframeOverlap> hits = index->Query(cam, near_x);
  ASSERT_FALSE(hits.empty());
  EXPECT_EQ(hits[0].frame, 0);
  EXPECT_GT(hits[0].fraction, 0.2);
  for (const KeyframeOverlap& h : hits) EXPECT_NE(h.frame, 2);
  // The same view with a depth range ending 1 m short of the wall: the
  // wall's voxels are out of range.
  Camera short_range = cam;
  short_range.depth_max_m = 1.0;
  for (const KeyframeOverlap& h : index->Query(short_range, near_x)) {
    EXPECT_NE(h.frame, 0) << h.shared_voxels;
  }
  // Looking at the +y wall's corner with +x: keyframes 0 and 1 both.
  const Rigid3d corner = annotation::testing::LookAt({0, 0, 1.5}, {3, 3, 1.5});
  hits = index->Query(cam, corner);
  std::vector<int> frames;
  for (const KeyframeOverlap& h : hits) frames.push_back(h.frame);
  EXPECT_NE(std::find(frames.begin(), frames.end(), 0), frames.end());
  EXPECT_NE(std::find(frames.begin(), frames.end(), 1), frames.end());
  EXPECT_EQ(std::find(frames.begin(), frames.end(), 2), frames.end());
  EXPECT_EQ(std::find(frames.begin(), frames.end(), 3), frames.end());
}

// The image-by-image builder (any images: e.g. every training image) gives
// what the caller numbers them as, and rejects depth of the wrong size.
TEST_F(KeyframesTest, IndexBuilderTakesImagesOfAnySet) {
  StatusOr<KeyframeIndexBuilder> b = KeyframeIndexBuilder::Create();
  ASSERT_TRUE(b.ok()) << b.status();
  for (int i = 0; i < 4; ++i) {
    for (size_t c = 0; c < rig_.cameras.size(); ++c) {
      const Rigid3d pose =
          *frames_[i].world_from_base * rig_.cameras[c].base_from_camera;
      ASSERT_TRUE(b->Add(100 + i, static_cast<int>(c), rig_.cameras[c], pose,
                         frames_[i].images[c].depth)
                      .ok());
    }
  }
  Status bad =
      b->Add(7, 0, rig_.cameras[0], Rigid3d(), cv::Mat(3, 3, CV_32FC1));
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("camera " + rig_.cameras[0].name),
            std::string::npos)
      << bad;
  const KeyframeIndex index = b->Finish();
  EXPECT_EQ(index.num_images(), 4 * rig_.cameras.size());  // not the bad one
  const Rigid3d near_x =
      annotation::testing::LookAt({1, 0.5, 1.5}, {3, 0.5, 1.5});
  std::vector<KeyframeOverlap> hits = index.Query(rig_.cameras[0], near_x);
  ASSERT_FALSE(hits.empty());
  EXPECT_EQ(hits[0].frame, 100);  // the +x wall's frame, as numbered
  for (const KeyframeOverlap& h : hits) EXPECT_NE(h.frame, 7);
  EXPECT_FALSE(KeyframeIndexBuilder::Create({0.0, 4, 4}).ok());
}

}  // namespace
}  // namespace rir::place
