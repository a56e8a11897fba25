// objects/BuildLibrary through the plugin, on an in-memory sequence of two
// boxes on a floor with a blocky world-anchored texture (SIFT finds
// corners, and they agree across views): tick 0 is unplaced (no trajectory
// pose), tick 5 has no label map, ticks 1..4 build the library. The output
// loads with LoadObjectLibrary, and its cluster points lie on their own
// box's surface when brought to world by the clusters' training poses.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/place/object_library.h"
#include "plugins/annotation/test_scene.h"

namespace rir::objects {
namespace {

namespace fs = std::filesystem;
using annotation::testing::Box;

constexpr int32_t kFloor = 1, kStorageBox = 11, kBook = 12;

std::vector<Box> Scene() {
  return {Box{{-2, -2, -0.1}, {2, 2, 0}, kFloor, {90, 90, 90}},
          Box{{-0.15, -0.1, 0}, {0.15, 0.1, 0.2}, kStorageBox, {0, 0, 0}},
          Box{{0.38, 0.21, 0}, {0.63, 0.39, 0.1}, kBook, {0, 0, 0}}};
}

InstanceTable SceneInstances() {
  InstanceTable t;
  t.instances[kFloor] = InstanceInfo{kFloor, "floor", false, {0, 0, 0}, ""};
  t.instances[kStorageBox] =
      InstanceInfo{kStorageBox, "storage_box", true, {0, 0, 0}, ""};
  t.instances[kBook] = InstanceInfo{kBook, "book", true, {0, 0, 0}, ""};
  return t;
}

// 320 x 240 at 280 px focal: the boxes span about 100 px at 0.9 m.
Rig SceneRig() {
  Rig rig = annotation::testing::TestRig();
  Camera& cam = rig.cameras[0];
  cam.width = 320;
  cam.height = 240;
  cam.fx = cam.fy = 280.0;
  cam.cx = 159.5;
  cam.cy = 119.5;
  return rig;
}

// Replaces the gentle texture by 1.7 cm cells of random colour, anchored
// to the world (the cell grid is offset by half a cell so that no face of
// the scene lies on a cell boundary).
void Texture(const Camera& cam, RigFrame* frame) {
  const cv::Mat& depth = frame->images[0].depth;
  cv::Mat& color = frame->images[0].color;
  const Rigid3d& world_from_camera = *frame->world_from_camera[0];
  constexpr double kCell = 0.017;
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const float z = depth.at<float>(v, u);
      if (z <= 0) continue;
      const Eigen::Vector3d pc((u - cam.cx) / cam.fx * z,
                               (v - cam.cy) / cam.fy * z, z);
      const Eigen::Vector3d p = world_from_camera * pc;
      uint64_t h = 1469598103934665603ull;
      for (int k = 0; k < 3; ++k) {
        const auto cell = static_cast<int64_t>(std::floor(p[k] / kCell + 0.5));
        h = (h ^ static_cast<uint64_t>(cell + 1000)) * 1099511628211ull;
      }
      h ^= h >> 29;
      color.at<cv::Vec3b>(v, u) =
          cv::Vec3b(static_cast<uchar>(h), static_cast<uchar>(h >> 8),
                    static_cast<uchar>(h >> 16));
    }
  }
}

// Distance from p to the surface of box b.
double ToSurface(const Box& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d c = (b.min_m + b.max_m) / 2,
                        h = (b.max_m - b.min_m) / 2;
  const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
  const double outside = q.cwiseMax(0.0).norm();
  return outside > 0 ? outside : -q.maxCoeff();
}

class BuildLibraryNodeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load("objects", NodeRegistry::Global());
    ASSERT_TRUE(info.ok()) << info.status();
  }
  void SetUp() override {
    rig_ = SceneRig();
    const Eigen::Vector3d target(0.25, 0.15, 0.08);
    for (int t = 0; t <= 5; ++t) {
      // 12 degrees apart, 0.9 m from the target, 0.55 m up.
      const double a = -0.5 + 0.21 * t;
      const Eigen::Vector3d eye =
          target +
          Eigen::Vector3d(-0.75 * std::cos(a), -0.75 * std::sin(a), 0.5);
      frames_.push_back(annotation::testing::RenderFrame(
          Scene(), rig_, annotation::testing::LookAt(eye, target), t));
      Texture(rig_.cameras[0], &frames_.back());
    }
    dir_ = fs::temp_directory_path() /
           ("rir_objects_node_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    // Tick 0 is unplaced.
    trajectory_ = annotation::testing::TrajectoryWithout(frames_, {0});
    // Label maps of ticks 0..4 (tick 0 is unplaced; tick 5 has none).
    labels_ = annotation::testing::WriteLabelFiles(
        rig_, frames_, {0, 1, 2, 3, 4}, SceneInstances(), dir_ / "place");
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Feed(NodeRunner& runner) const {
    annotation::testing::FeedBuilder(runner, rig_, frames_, trajectory_,
                                     labels_);
  }

  Rig rig_;
  std::vector<RigFrame> frames_;
  Trajectory trajectory_;
  ArtifactList labels_;
  fs::path dir_;
};

TEST_F(BuildLibraryNodeTest, BuildsTheLibraryOfTheMovableInstances) {
  const std::string out = (dir_ / "place/objects").string();
  NodeRunner runner("type: objects/BuildLibrary\nparams: {dir: \"" + out +
                    "\"}");
  Feed(runner);
  const Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  EXPECT_EQ(runner.counters().at("images"), 4);                 // ticks 1..4
  EXPECT_EQ(runner.counters().at("images_without_labels"), 1);  // tick 5
  EXPECT_EQ(runner.counters().at("objects"), 2);
  const ArtifactList& files =
      *runner.Outputs("ARTIFACTS").at(0).Get<ArtifactList>().value();
  ASSERT_EQ(files.items.size(), 1u);
  EXPECT_EQ(files.items[0].kind, "objects");
  EXPECT_EQ(files.items[0].path, out);
  EXPECT_EQ(files.items[0].made_by, "objects/BuildLibrary");
  EXPECT_EQ(files.items[0].count, 2);

  StatusOr<ObjectLibrary> lib = LoadObjectLibrary(out);
  ASSERT_TRUE(lib.ok()) << lib.status();
  EXPECT_EQ(lib->made_by, "objects/BuildLibrary");
  ASSERT_EQ(lib->objects.size(), 2u);  // the floor is not movable
  EXPECT_EQ(lib->objects[0].id, kStorageBox);
  EXPECT_EQ(lib->objects[1].id, kBook);
  EXPECT_EQ(runner.counters().at("clusters"),
            static_cast<double>(lib->objects[0].clusters.size() +
                                lib->objects[1].clusters.size()));
  const std::vector<Box> scene = Scene();
  for (const ObjectModel& object : lib->objects) {
    const Box& own = object.id == kStorageBox ? scene[1] : scene[2];
    EXPECT_EQ(object.category,
              object.id == kStorageBox ? "storage_box" : "book");
    EXPECT_LE(object.num_images, 4);
    // Neighbouring views share most keypoints: one cluster holds them all.
    ASSERT_FALSE(object.clusters.empty()) << object.id;
    EXPECT_GE(object.clusters[0].members.size(), 3u) << object.id;
    std::set<int64_t> ticks;
    double sum2 = 0;
    int n = 0;
    for (const ObjectCluster& c : object.clusters) {
      for (const ClusterMember& m : c.members) ticks.insert(m.key.tick);
      for (const Eigen::Vector3f& pc : c.points) {
        const double d =
            ToSurface(own, c.world_from_cluster * pc.cast<double>());
        sum2 += d * d;
        ++n;
      }
    }
    // Never the unplaced tick 0 or the unlabelled tick 5.
    EXPECT_EQ(ticks.count(0), 0u) << object.id;
    EXPECT_EQ(ticks.count(5), 0u) << object.id;
    ASSERT_GT(n, 50) << object.id;
    EXPECT_LT(std::sqrt(sum2 / n), 0.003) << object.id;  // exact depth
    // The PCA box of the labelled voxels holds the seen faces: its longest
    // side is at least the box's longest edge and at most its diagonal
    // (PCA axes of a partly seen box need not be the box's edges).
    std::vector<double> size = {object.box.size_m.x(), object.box.size_m.y(),
                                object.box.size_m.z()};
    std::vector<double> truth = {own.max_m.x() - own.min_m.x(),
                                 own.max_m.y() - own.min_m.y(),
                                 own.max_m.z() - own.min_m.z()};
    std::sort(size.begin(), size.end());
    std::sort(truth.begin(), truth.end());
    EXPECT_GE(size[2], truth[2] - 0.02) << object.id;
    EXPECT_LE(size[2], std::sqrt(truth[0] * truth[0] + truth[1] * truth[1] +
                                 truth[2] * truth[2]) +
                           0.02)
        << object.id;
  }
}

TEST_F(BuildLibraryNodeTest, EmptyDirIsAnError) {
  NodeRunner runner("type: objects/BuildLibrary\nparams: {dir: \"\"}");
  Feed(runner);
  const Status run = runner.Run();
  EXPECT_FALSE(run.ok());
  EXPECT_NE(run.message().find("`dir`"), std::string::npos) << run;
}

}  // namespace
}  // namespace rir::objects
