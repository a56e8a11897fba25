#include "engine/vision/io/vision_types_io.h"

#include <gtest/gtest.h>

#include "engine/vision/io/io_test_util.h"
#include "engine/vision/types.h"

namespace rir {
namespace {
using testing::TempDir;

template <typename T>
StatusOr<T> RoundTrip(TypeRegistry& registry, const T& value,
                      const std::string& path) {
  RIR_RETURN_IF_ERROR(registry.Save(Packet::Make<T>(value), path));
  RIR_ASSIGN_OR_RETURN(Packet packet, registry.Load(TypeKey<T>(), path));
  RIR_ASSIGN_OR_RETURN(const T* loaded, packet.Get<T>());
  return *loaded;
}

TEST(VisionTypesIo, RegistersEveryKeyIdempotently) {
  TypeRegistry registry;
  ASSERT_TRUE(RegisterVisionTypes(registry).ok());
  ASSERT_TRUE(RegisterVisionTypes(registry).ok());
  for (const char* key : {"rir.Rigid3d", "rir.Pose2d", "rir.Camera", "rir.Rig",
                          "rir.RgbdImage", "rir.LabelMap", "rir.RigFrame",
                          "rir.Trajectory", "rir.InstanceTable"}) {
    const TypeInfo* info = registry.Find(key);
    ASSERT_NE(info, nullptr) << key;
    EXPECT_FALSE(info->human_name.empty());
    EXPECT_TRUE(info->save && info->load) << key;
  }
}

TEST(VisionTypesIo, SaveLoadRoundTrips) {
  TypeRegistry registry;
  ASSERT_TRUE(RegisterVisionTypes(registry).ok());
  TempDir dir;
  const Rigid3d pose(Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5),
                     Eigen::Vector3d(1, 2, 3));
  StatusOr<Rigid3d> p = RoundTrip(registry, pose, dir / "pose.yaml");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_LT((p->translation - pose.translation).norm(), 1e-15);
  StatusOr<Pose2d> p2 = RoundTrip(registry, Pose2d{1.5, -2, 0.25}, dir / "p2");
  ASSERT_TRUE(p2.ok()) << p2.status();
  EXPECT_EQ(p2->yaw_rad, 0.25);

  RigFrame frame;
  frame.tick = 7;
  frame.timestamp_s = 1.25;
  frame.world_from_base = pose;
  RgbdImage image;
  image.color = cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3));
  image.depth = cv::Mat(6, 8, CV_32FC1, cv::Scalar(1.234f));
  frame.images = {image, image};
  frame.images[1].camera_index = 1;
  frame.world_from_camera = {std::nullopt, pose};
  frame.labels = {LabelMap{cv::Mat(6, 8, CV_32SC1, cv::Scalar(9))},
                  std::nullopt};
  StatusOr<RigFrame> f = RoundTrip(registry, frame, dir / "frame");
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->tick, 7);
  ASSERT_EQ(f->images.size(), 2u);
  EXPECT_EQ(f->images[1].camera_index, 1);
  EXPECT_NEAR(f->images[0].depth.at<float>(2, 2), 1.234, 1e-6);
  EXPECT_FALSE(f->world_from_camera[0]);
  ASSERT_TRUE(f->world_from_camera[1]);
  ASSERT_TRUE(f->labels[0]);
  EXPECT_EQ(f->labels[0]->ids.at<int32_t>(0, 0), 9);
  EXPECT_FALSE(f->labels[1]);

  StatusOr<RgbdImage> rgbd = RoundTrip(registry, image, dir / "rgbd");
  ASSERT_TRUE(rgbd.ok()) << rgbd.status();
  EXPECT_EQ(rgbd->color.at<cv::Vec3b>(1, 1), cv::Vec3b(1, 2, 3));

  // Loading what is not there fails with the path, never crashes.
  StatusOr<Packet> missing = registry.Load("rir.RigFrame", dir / "nothing");
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(testing::Contains(missing.status().ToString(), "nothing"));
}

}  // namespace
}  // namespace rir
