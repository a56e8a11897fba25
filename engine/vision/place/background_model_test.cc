// The background model on a box room rendered analytically
// (background_test_scene.h): the render of a new pose against the analytic
// depth, the free-space query, and the file round trip through octomap's
// own reader and ours, with the errors of corrupt files.

#include "engine/vision/place/background_model.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "engine/vision/place/background_render.h"
#include "engine/vision/place/background_test_scene.h"

namespace rir {
namespace {

namespace fs = std::filesystem;
using namespace background_test;

constexpr double kResolution = 0.05;

BackgroundModel BuildRoom(bool with_labels = true) {
  StatusOr<BackgroundModel> model =
      BuildRoomModel(kResolution, with_labels, "background_model_test");
  EXPECT_TRUE(model.ok()) << model.status();
  return model.ok() ? std::move(*model) : BackgroundModel();
}

// The labelled room, built once for the tests that only read it.
const BackgroundModel& Room() {
  static const BackgroundModel model = BuildRoom();
  return model;
}

TEST(BackgroundModelTest, RenderOfNewPoseMatchesAnalyticDepth) {
  const BackgroundModel& model = Room();
  ASSERT_GT(model.leaves().size(), 1000u);
  const Camera cam = TestCamera();
  // A pose not among the training views: nearer a corner, looking across.
  const Rigid3d pose = LookPose(Eigen::Vector3d(2.0, 1.4, 1.0), 0.6, -0.2);
  cv::Mat depth, labels, color;
  RenderRoom(cam, pose, /*with_box=*/false, &depth, &labels, &color);
  BackgroundRenderer renderer(model);
  BackgroundRender out;
  renderer.Render(cam, pose, &out);
  BackgroundRender cast;
  RenderBackgroundByRayCast(model, cam, pose, 8.0, &cast);
  int64_t n = 0, agree = 0, agree_cast = 0, holes = 0, nearer = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      ++n;
      const float truth = depth.at<float>(v, u);
      agree += std::abs(out.depth.at<float>(v, u) - truth) <= kResolution;
      holes += out.depth.at<float>(v, u) == 0;
      nearer += out.depth.at<float>(v, u) > 0 &&
                out.depth.at<float>(v, u) < truth - kResolution;
      agree_cast += std::abs(cast.depth.at<float>(v, u) - truth) <= kResolution;
    }
  }
  std::cout << "within a voxel: projection " << agree << ", ray cast "
            << agree_cast << " of " << n << " pixels\n";
  // Behind the movable box the room was seen from other views, so the
  // background is complete but for a few pixels at its silhouette.
  EXPECT_GT(static_cast<double>(agree) / n, 0.97)
      << agree << " / " << n << ", holes " << holes << ", nearer " << nearer;
  // Voxel centres: within one edge on most pixels only.
  EXPECT_GT(static_cast<double>(agree_cast) / n, 0.75)
      << agree_cast << " / " << n;
  // Labels: the room's instance, never the movable box.
  int64_t box_labels = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      box_labels += out.instance.at<int32_t>(v, u) == 2;
    }
  }
  EXPECT_EQ(box_labels, 0);
  EXPECT_EQ(out.instance.at<int32_t>(240, 320), 1);
}

TEST(BackgroundModelTest, FreeSpaceQuery) {
  const BackgroundModel& model = Room();
  EXPECT_EQ(model.Query(Eigen::Vector3d(2.0, 1.0, 1.3)),
            BackgroundSpace::kFree);
  EXPECT_EQ(model.Query(Eigen::Vector3d(3.0, 0.5, 1.0)),
            BackgroundSpace::kFree);
  // On the walls and the floor.
  EXPECT_EQ(model.Query(Eigen::Vector3d(4.0, 1.5, 1.2)),
            BackgroundSpace::kOccupied);
  EXPECT_EQ(model.Query(Eigen::Vector3d(1.0, 0.0, 1.0)),
            BackgroundSpace::kOccupied);
  EXPECT_EQ(model.Query(Eigen::Vector3d(1.0, 2.0, 0.0)),
            BackgroundSpace::kOccupied);
  // Behind a wall, and inside the movable box (never seen): unknown.
  EXPECT_EQ(model.Query(Eigen::Vector3d(4.3, 1.5, 1.2)),
            BackgroundSpace::kUnknown);
  EXPECT_EQ(model.Query(Eigen::Vector3d(2.0, 1.5, 0.2)),
            BackgroundSpace::kUnknown);
  // The box's surface is not structure: just above it is free.
  EXPECT_EQ(model.Query(Eigen::Vector3d(2.0, 1.5, 0.55)),
            BackgroundSpace::kFree);
  EXPECT_EQ(model.FindLeaf(Eigen::Vector3d(2.0, 1.5, 0.41)), nullptr);
  // A pixel: the centre of a view at half the wall's depth is free, at the
  // wall's depth occupied, beyond it unknown.
  const Camera cam = TestCamera();
  const Rigid3d pose = LookPose(Eigen::Vector3d(2.0, 1.5, 1.2), 0.0, 0.0);
  EXPECT_EQ(model.QueryPixel(cam, pose, 319.5, 239.5, 1.0),
            BackgroundSpace::kFree);
  EXPECT_EQ(model.QueryPixel(cam, pose, 319.5, 239.5, 2.0),
            BackgroundSpace::kOccupied);
  EXPECT_EQ(model.QueryPixel(cam, pose, 319.5, 239.5, 2.4),
            BackgroundSpace::kUnknown);
}

TEST(BackgroundModelTest, WithoutLabelsEverySurfaceIsStructure) {
  const BackgroundModel model = BuildRoom(/*with_labels=*/false);
  EXPECT_NE(model.FindLeaf(Eigen::Vector3d(2.0, 1.5, 0.39)), nullptr);
  EXPECT_EQ(model.Query(Eigen::Vector3d(2.0, 1.5, 0.39)),
            BackgroundSpace::kOccupied);
}

class BackgroundFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rir_background_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    bt_ = (dir_ / "background.bt").string();
    labels_ = (dir_ / "background_labels.bin").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  static std::string Read(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }
  static void Write(const std::string& p, const std::string& s) {
    std::ofstream(p, std::ios::binary) << s;
  }
  std::string Error() {
    StatusOr<BackgroundModel> m = LoadBackground(bt_, labels_);
    return m.ok() ? "" : m.status().ToString();
  }
  fs::path dir_;
  std::string bt_, labels_;
};

TEST_F(BackgroundFilesTest, RoundTripThroughOctomapAndOurReader) {
  const BackgroundModel& model = Room();
  ASSERT_TRUE(model.Write(bt_, labels_).ok());
  // Octomap's own reader: every leaf of the side table is occupied there.
  octomap::OcTree tree(bt_);
  EXPECT_DOUBLE_EQ(tree.getResolution(), kResolution);
  int64_t occupied_in_tree = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (tree.isNodeOccupied(*it)) ++occupied_in_tree;
  }
  EXPECT_GT(occupied_in_tree, 0);
  for (const BackgroundLeaf& l : model.leaves()) {
    const octomap::OcTreeNode* n =
        tree.search(octomap::OcTreeKey(l.key[0], l.key[1], l.key[2]));
    ASSERT_NE(n, nullptr);
    ASSERT_TRUE(tree.isNodeOccupied(n));
  }
  // Ours: the same leaves and payload, and the same answers.
  StatusOr<BackgroundModel> back = LoadBackground(bt_, labels_);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->leaves().size(), model.leaves().size());
  for (size_t i = 0; i < model.leaves().size(); ++i) {
    const BackgroundLeaf& a = model.leaves()[i];
    const BackgroundLeaf& b = back->leaves()[i];
    ASSERT_TRUE(std::equal(a.key, a.key + 3, b.key));
    ASSERT_EQ(a.instance, b.instance);
    ASSERT_EQ(a.category, b.category);
    ASSERT_EQ(a.color_bgr, b.color_bgr);
    ASSERT_EQ(a.hits, b.hits);
    ASSERT_TRUE(a.center_m.isApprox(b.center_m));
    ASSERT_LT((a.surface_m - b.surface_m).norm(), 1e-6);
    ASSERT_LT((a.normal - b.normal).norm(), 1e-6);
  }
  EXPECT_EQ(back->categories(), model.categories());
  EXPECT_EQ(back->made_by(), "background_model_test");
  EXPECT_EQ(back->Summary().occupied_leaves, model.Summary().occupied_leaves);
  EXPECT_EQ(back->Query(Eigen::Vector3d(2.0, 1.0, 1.3)),
            BackgroundSpace::kFree);
  EXPECT_EQ(back->Query(Eigen::Vector3d(4.0, 1.5, 1.2)),
            BackgroundSpace::kOccupied);
}

TEST_F(BackgroundFilesTest, CorruptFilesFailNamingTheFile) {
  const BackgroundModel& model = Room();
  ASSERT_TRUE(model.Write(bt_, labels_).ok());
  const std::string bt = Read(bt_), labels = Read(labels_);

  fs::remove(labels_);
  EXPECT_NE(Error().find(labels_ + ": no such file"), std::string::npos);

  Write(labels_, labels.substr(0, labels.size() - 7));
  EXPECT_NE(Error().find("(truncated)"), std::string::npos) << Error();
  Write(labels_, labels.substr(0, 10));
  EXPECT_NE(Error().find(labels_ + ": truncated"), std::string::npos)
      << Error();

  std::string other = labels;
  other[8] = 1;  // version 1: one face per leaf
  Write(labels_, other);
  EXPECT_NE(Error().find("format version 1, this build reads version 2"),
            std::string::npos)
      << Error();
  other = labels;
  other[0] = 'X';
  Write(labels_, other);
  EXPECT_NE(Error().find("not a background label table"), std::string::npos);

  Write(labels_, labels);
  Write(bt_, bt.substr(0, bt.size() / 2));
  EXPECT_NE(Error().find(bt_ + ": "), std::string::npos);
  EXPECT_NE(Error().find("truncated, changed"), std::string::npos) << Error();
  fs::remove(bt_);
  EXPECT_NE(Error().find(bt_ + ": no such file"), std::string::npos);

  // A tree of another resolution beside this label table.
  octomap::OcTree coarse(0.1);
  coarse.updateNode(octomap::point3d(1, 1, 1), true);
  ASSERT_TRUE(coarse.writeBinary(bt_));
  EXPECT_NE(Error().find("resolution 0.100000 m"), std::string::npos)
      << Error();
  EXPECT_NE(Error().find("not a pair"), std::string::npos);

  Write(bt_, bt);
  EXPECT_EQ(Error(), "");
}

TEST(BackgroundBuilderTest, RejectsBadInput) {
  EXPECT_FALSE(BackgroundBuilder::Create({0.0, 2, 4.5, false}, {}).ok());
  EXPECT_FALSE(BackgroundBuilder::Create({0.02, 0, 4.5, false}, {}).ok());
  StatusOr<BackgroundBuilder> b =
      BackgroundBuilder::Create(BackgroundOptions(), TestInstances());
  ASSERT_TRUE(b.ok());
  const Camera cam = TestCamera();
  const Rigid3d pose = LookPose(Eigen::Vector3d(2, 1.5, 1.2), 0, 0);
  cv::Mat depth, labels, color;
  RenderRoom(cam, pose, false, &depth, &labels, &color);
  labels.at<int32_t>(10, 10) = 99;
  const Status s = b->Insert(cam, pose, depth, color, labels);
  EXPECT_NE(s.ToString().find("label 99 of camera cam0 is not in the "
                              "instance table"),
            std::string::npos)
      << s.ToString();
  EXPECT_FALSE(
      b->Insert(cam, pose, cv::Mat(10, 10, CV_32FC1), color, cv::Mat()).ok());
}

}  // namespace
}  // namespace rir
