#include "plugins/annotation/test_scene.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "engine/runtime/node_registry.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/rig_sequence_writer.h"

namespace rir::annotation::testing {

Rig TestRig() {
  Camera cam;
  cam.name = "cam0";
  cam.width = 160;
  cam.height = 120;
  cam.fx = cam.fy = 120.0;
  cam.cx = 79.5;
  cam.cy = 59.5;
  cam.depth_min_m = 0.1;
  cam.depth_max_m = 10.0;
  Rig rig;
  rig.cameras.push_back(cam);
  return rig;
}

Rigid3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();  // optical axis
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());  // image right
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // image down
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return Rigid3d(Eigen::Quaterniond(r), eye);
}

RigFrame RenderFrame(const std::vector<Box>& boxes, const Rig& rig,
                     const Rigid3d& world_from_camera, int64_t tick) {
  const Camera& cam = rig.cameras[0];
  RgbdImage image;
  image.depth = cv::Mat(cam.height, cam.width, CV_32FC1, cv::Scalar(0));
  image.color = cv::Mat(cam.height, cam.width, CV_8UC3, cv::Scalar(0, 0, 0));
  LabelMap labels;
  labels.ids = cv::Mat(cam.height, cam.width, CV_32SC1, cv::Scalar(0));
  const Eigen::Matrix3d r = world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d o = world_from_camera.translation;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d ray_c((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy,
                                  1.0);  // z = 1: t is the depth
      const Eigen::Vector3d d = r * ray_c;
      double best = std::numeric_limits<double>::infinity();
      const Box* hit = nullptr;
      for (const Box& b : boxes) {
        double t0 = 0.0, t1 = best;
        for (int k = 0; k < 3 && t0 <= t1; ++k) {
          if (std::abs(d[k]) < 1e-12) {
            if (o[k] < b.min_m[k] || o[k] > b.max_m[k]) t0 = t1 + 1;
            continue;
          }
          double ta = (b.min_m[k] - o[k]) / d[k];
          double tb = (b.max_m[k] - o[k]) / d[k];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
        }
        if (t0 <= t1 && t0 > 1e-6 && t0 < best) best = t0, hit = &b;
      }
      if (hit == nullptr) continue;
      image.depth.at<float>(v, u) = static_cast<float>(best);
      labels.ids.at<int32_t>(v, u) = hit->id;
      // A gentle world-anchored texture: colour agrees across views.
      const Eigen::Vector3d p = o + best * d;
      const int shade =
          static_cast<int>(10.0 * std::sin(p.x() * 20) * std::cos(p.z() * 20));
      cv::Vec3b c = hit->color_bgr;
      for (int k = 0; k < 3; ++k) {
        c[k] = cv::saturate_cast<uchar>(c[k] + shade);
      }
      image.color.at<cv::Vec3b>(v, u) = c;
    }
  }
  RigFrame frame;
  frame.tick = tick;
  frame.timestamp_s = tick / 30.0;
  frame.images.push_back(image);
  frame.world_from_base = world_from_camera;
  frame.world_from_camera.push_back(world_from_camera);
  frame.labels.push_back(labels);
  return frame;
}

InstanceTable BoxesTruth() {
  InstanceTable t;
  auto add = [&t](int32_t id, const char* category) {
    InstanceInfo info;
    info.id = id;
    info.category = category;
    t.instances[id] = info;
  };
  add(1, "storage_box");
  add(2, "storage_box");
  add(3, "coffee_mug");
  add(10, "wall");
  return t;
}

AnnotationNodeTest::AnnotationNodeTest(std::string scratch_name)
    : scratch_name_(std::move(scratch_name)) {}

void AnnotationNodeTest::SetUpTestSuite() {
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load("annotation", NodeRegistry::Global());
  ASSERT_TRUE(info.ok()) << info.status();
}

void AnnotationNodeTest::SetUp() {
  if (scratch_name_.empty()) return;
  dir_ = std::filesystem::temp_directory_path() /
         (scratch_name_ + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir_);
  std::filesystem::create_directories(dir_);
}

void AnnotationNodeTest::TearDown() {
  if (!dir_.empty()) std::filesystem::remove_all(dir_);
}

Trajectory TrajectoryWithout(const std::vector<RigFrame>& frames,
                             const std::vector<int64_t>& unplaced) {
  Trajectory trajectory;
  for (const RigFrame& f : frames) {
    if (std::find(unplaced.begin(), unplaced.end(), f.tick) != unplaced.end() ||
        !f.world_from_base) {
      continue;
    }
    trajectory.entries.push_back({f.timestamp_s, *f.world_from_base});
  }
  return trajectory;
}

ArtifactList WriteLabelFiles(const Rig& rig,
                             const std::vector<RigFrame>& frames,
                             const std::vector<int64_t>& ticks,
                             const InstanceTable& instances,
                             const std::filesystem::path& dir) {
  int64_t written = 0;
  for (const RigFrame& f : frames) {
    if (std::find(ticks.begin(), ticks.end(), f.tick) == ticks.end()) continue;
    for (size_t c = 0; c < f.labels.size() && c < rig.cameras.size(); ++c) {
      if (!f.labels[c]) continue;
      const std::filesystem::path path = dir / "labels" / rig.cameras[c].name /
                                         (TickFileStem(f.tick) + ".png");
      const Status s = WriteLabelImage(path.string(), f.labels[c]->ids);
      EXPECT_TRUE(s.ok()) << s;
      ++written;
    }
  }
  const Status s =
      WriteInstanceTable(instances, (dir / "instances.yaml").string());
  EXPECT_TRUE(s.ok()) << s;
  ArtifactList labels;
  labels.items.push_back(
      {"labels", (dir / "labels").string(), true, "", "test", written});
  labels.items.push_back(
      {"instances", (dir / "instances.yaml").string(), false, "", "test", -1});
  return labels;
}

void FeedBuilder(NodeRunner& runner, const Rig& rig,
                 const std::vector<RigFrame>& frames,
                 const Trajectory& trajectory, const ArtifactList& labels) {
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  runner.SetSide("SEQUENCE", InMemorySequencePacket(rig, frames).value());
  runner.SetSide("RIG", Packet::Make(rig));
  runner.SetSide("TRAJECTORY", Packet::Make(trajectory));
  runner.SetSide("LABELS", Packet::Make(labels));
}

}  // namespace rir::annotation::testing
