// baselines/NearestPoseLabels and baselines/WarpTrainingLabels through the
// plugin, on the box room of the place tests with a movable box: training
// sees it by the +x wall; in the test frames it stands by the +y wall and a
// new box stands by the -x wall. Both baselines take the ground-truth poses
// and training labels.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "plugins/place/box_room.h"

namespace rir::baselines {
namespace {

namespace fs = std::filesystem;
using place::testing::Box;
using place::testing::BoxRoom;
using place::testing::Looking;
using place::testing::RenderFrame;

constexpr int32_t kMovedBox = 7, kNewBox = 8;

std::vector<Box> Room(bool test) {
  std::vector<Box> boxes = BoxRoom();
  if (!test) {
    boxes.push_back(
        Box{{2.0, -0.4, 0}, {2.6, 0.4, 0.8}, kMovedBox, {30, 30, 160}});
  } else {
    boxes.push_back(
        Box{{-0.4, 2.0, 0}, {0.4, 2.6, 0.8}, kMovedBox, {30, 30, 160}});
    boxes.push_back(
        Box{{-2.6, -0.4, 0}, {-2.0, 0.4, 0.8}, kNewBox, {160, 40, 40}});
  }
  return boxes;
}

class BaselinesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load("baselines", NodeRegistry::Global());
    ASSERT_TRUE(info.ok()) << info.status();
  }
  void SetUp() override {
    rig_ = place::testing::TestRig();
    // Training: the four walls, looking down at the floor.
    const std::vector<Eigen::Vector3d> train = {
        {3, 0, 0.5}, {0, 3, 0.5}, {-3, 0, 0.5}, {0, -3, 0.5}, {3, 3, 0.5}};
    for (size_t i = 0; i < train.size(); ++i) {
      train_.push_back(RenderFrame(Room(false), rig_, Looking(train[i]),
                                   static_cast<int64_t>(i)));
    }
    // Test: slightly turned views of the same walls.
    const std::vector<Eigen::Vector3d> test = {
        {3, 0.3, 0.5}, {0.3, 3, 0.5}, {-3, -0.3, 0.5}};
    for (size_t i = 0; i < test.size(); ++i) {
      test_.push_back(RenderFrame(Room(true), rig_, Looking(test[i]),
                                  static_cast<int64_t>(i)));
    }
    truth_ = place::testing::RoomInstances();
    truth_.instances[kMovedBox] = InstanceInfo{kMovedBox, "box", true, {}, ""};
    dir_ = fs::temp_directory_path() /
           ("rir_baselines_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `type` with `params` and returns the predicted map of each test
  // image; with `place_labels`, the training labels are those records
  // (TRAIN_LABELS) instead of the ground truth.
  std::vector<cv::Mat> Run(const std::string& type, const std::string& params,
                           const ArtifactList* place_labels = nullptr) {
    NodeRunner runner("type: " + type + "\nparams: {output_dir: \"" +
                      dir_.string() + "\", pixel_stride: 1, " + params + "}");
    EXPECT_TRUE(runner.status().ok()) << runner.status();
    runner.SetSide("SEQUENCE", InMemorySequencePacket(rig_, test_).value());
    runner.SetSide("RIG", Packet::Make(rig_));
    runner.SetSide("TRAIN_SEQUENCE",
                   InMemorySequencePacket(rig_, train_).value());
    runner.SetSide("TRAIN_RIG", Packet::Make(rig_));
    if (place_labels != nullptr) {
      runner.SetSide("TRAIN_LABELS", Packet::Make(*place_labels));
    } else {
      runner.SetSide("TRAIN_INSTANCES", Packet::Make(truth_));
    }
    const Status run = runner.Run();
    EXPECT_TRUE(run.ok()) << run;
    counters_ = runner.counters();
    std::vector<cv::Mat> out;
    for (size_t i = 0; i < test_.size(); ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "labels/cam0/%06zu.png", i);
      StatusOr<cv::Mat> ids = ReadLabelImage((dir_ / name).string());
      EXPECT_TRUE(ids.ok()) << ids.status();
      out.push_back(ids.ok() ? *ids : cv::Mat());
    }
    return out;
  }

  Rig rig_;
  std::vector<RigFrame> train_, test_;
  InstanceTable truth_;
  fs::path dir_;
  std::map<std::string, double> counters_;
};

bool Equal(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && cv::countNonZero(a != b) == 0;
}

TEST_F(BaselinesTest, NearestPoseCopiesOneTrainingMapPerTestImage) {
  const std::vector<cv::Mat> predicted =
      Run("baselines/NearestPoseLabels", "voxel_size_m: 0.2");
  ASSERT_EQ(predicted.size(), 3u);
  EXPECT_EQ(counters_.at("images_without_overlap"), 0);
  std::ifstream tsv(dir_ / "nearest.tsv");
  std::string line;
  std::getline(tsv, line);  // header
  for (size_t i = 0; i < predicted.size(); ++i) {
    int copies = 0, copied = -1;
    for (size_t t = 0; t < train_.size(); ++t) {
      if (Equal(predicted[i], train_[t].labels[0]->ids)) {
        ++copies;
        copied = static_cast<int>(t);
      }
    }
    EXPECT_EQ(copies, 1) << "test image " << i;
    // The training view of the same wall (the test views are turned
    // slightly from training views 0, 1, 2).
    EXPECT_EQ(copied, static_cast<int>(i));
    ASSERT_TRUE(std::getline(tsv, line));
    char expected[64];
    std::snprintf(expected, sizeof(expected), "cam0/%06zu\tcam0/%06d\t", i,
                  copied);
    EXPECT_EQ(line.rfind(expected, 0), 0u) << line;
  }
  StatusOr<InstanceTable> table =
      ReadInstanceTable((dir_ / "instances.yaml").string());
  ASSERT_TRUE(table.ok()) << table.status();
  EXPECT_TRUE(table->Find(kMovedBox) != nullptr);
}

TEST_F(BaselinesTest, PlaceLabelsLeaveOutImagesWithoutAMap) {
  // A place whose label maps cover training images 0, 2, 3 and 4: test
  // image 1 cannot copy training image 1, its nearest.
  const ArtifactList labels = annotation::testing::WriteLabelFiles(
      rig_, train_, {0, 2, 3, 4}, truth_, dir_ / "place");
  const std::vector<cv::Mat> predicted =
      Run("baselines/NearestPoseLabels", "voxel_size_m: 0.2", &labels);
  ASSERT_EQ(predicted.size(), 3u);
  EXPECT_EQ(counters_.at("training_images"), 5);
  EXPECT_EQ(counters_.at("training_images_labelled"), 4);
  EXPECT_TRUE(Equal(predicted[0], train_[0].labels[0]->ids));
  EXPECT_FALSE(Equal(predicted[1], train_[1].labels[0]->ids));
  int copies = 0;
  for (int64_t t : {0, 2, 3, 4})
    copies += Equal(predicted[1], train_[t].labels[0]->ids);
  EXPECT_EQ(copies, 1);
}

TEST_F(BaselinesTest, WarpLabelsNoMovedObjectAtItsNewPlaceAndNothingNew) {
  const std::vector<cv::Mat> predicted =
      Run("baselines/WarpTrainingLabels", "voxel_size_m: 0.2");
  ASSERT_EQ(predicted.size(), 3u);
  int64_t moved_px = 0, new_px = 0, static_px = 0, static_right = 0;
  for (size_t i = 0; i < predicted.size(); ++i) {
    const cv::Mat& truth = test_[i].labels[0]->ids;
    const cv::Mat& depth = test_[i].images[0].depth;
    for (int r = 0; r < truth.rows; ++r) {
      for (int c = 0; c < truth.cols; ++c) {
        if (depth.at<float>(r, c) <= 0) continue;
        const int32_t t = truth.at<int32_t>(r, c);
        const int32_t p = predicted[i].at<int32_t>(r, c);
        if (t == kMovedBox) {
          ++moved_px;
          EXPECT_NE(p, kMovedBox)
              << "image " << i << " (" << r << ", " << c << ")";
        } else if (t == kNewBox) {
          ++new_px;
          EXPECT_EQ(p, 0) << "image " << i << " (" << r << ", " << c << ")";
        } else {
          ++static_px;
          static_right += p == t;
          // The box's old place shows the wall and floor behind it now.
          EXPECT_NE(p, kMovedBox);
        }
      }
    }
  }
  EXPECT_GT(moved_px, 500);
  EXPECT_GT(new_px, 500);
  // What stayed is labelled where training saw it.
  EXPECT_GT(static_right, 0.8 * static_px)
      << static_right << " of " << static_px;
  EXPECT_GT(counters_.at("sources_per_image"), 1);
}

TEST_F(BaselinesTest, GroundTruthNeedsTheTrainingInstanceTable) {
  NodeRunner runner(
      "type: baselines/WarpTrainingLabels\nparams: {output_dir: \"" +
      dir_.string() + "\"}");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  runner.SetSide("SEQUENCE", InMemorySequencePacket(rig_, test_).value());
  runner.SetSide("RIG", Packet::Make(rig_));
  runner.SetSide("TRAIN_SEQUENCE",
                 InMemorySequencePacket(rig_, train_).value());
  runner.SetSide("TRAIN_RIG", Packet::Make(rig_));
  const Status run = runner.Run();
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.ToString().find("TRAIN_INSTANCES"), std::string::npos) << run;
}

}  // namespace
}  // namespace rir::baselines
