// The dense cloud's voxel filter (mean position and colour, majority label)
// and its PLY file read back by our reader.

#include "engine/vision/place/dense_cloud.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "engine/vision/io/ply_writer.h"
#include "plugins/place/box_room.h"

namespace rir::place {
namespace {

namespace fs = std::filesystem;

Camera TinyCamera() {
  Camera c;
  c.name = "cam0";
  c.width = 4;
  c.height = 1;
  c.fx = c.fy = 100;
  c.cx = 1.5;
  c.cy = 0;
  c.depth_min_m = 0.1;
  c.depth_max_m = 10;
  return c;
}

// Four pixels at depth 1 m, 1 cm apart at x = -1.5, -0.5, 0.5, 1.5 cm:
// with 4 cm voxels the two left ones share voxel x in [-4, 0) cm and the
// two right ones [0, 4) cm.
TEST(DenseCloudTest, VoxelFilterAveragesAndVotes) {
  DenseCloudOptions o;
  o.voxel_size_m = 0.04;
  o.pixel_stride = 1;  // every one of the tiny image's pixels
  StatusOr<DenseCloudBuilder> b = DenseCloudBuilder::Create(o);
  ASSERT_TRUE(b.ok()) << b.status();
  RgbdImage img;
  img.depth = cv::Mat(1, 4, CV_32FC1, cv::Scalar(1.0f));
  img.color = cv::Mat(1, 4, CV_8UC3);
  img.color.at<cv::Vec3b>(0, 0) = {10, 20, 30};
  img.color.at<cv::Vec3b>(0, 1) = {30, 40, 50};
  img.color.at<cv::Vec3b>(0, 2) = {0, 0, 0};
  img.color.at<cv::Vec3b>(0, 3) = {100, 100, 100};
  cv::Mat ids = (cv::Mat_<int32_t>(1, 4) << 7, 7, 0, 9);
  Rigid3d pose;
  pose.translation = Eigen::Vector3d(0, 0, 0.5);  // z 1.5 m: voxel 37
  // Three images; the third labels the left voxel 8 twice: 7 still wins
  // (4 votes of 6), and the right voxel gets 9 (the 0s do not vote).
  ASSERT_TRUE(b->Add(TinyCamera(), pose, img, ids).ok());
  ASSERT_TRUE(b->Add(TinyCamera(), pose, img, ids).ok());
  cv::Mat other = (cv::Mat_<int32_t>(1, 4) << 8, 8, 0, 0);
  ASSERT_TRUE(b->Add(TinyCamera(), pose, img, other).ok());
  EXPECT_EQ(b->num_points_added(), 12);
  EXPECT_EQ(b->num_voxels(), 2);
  InstanceTable table;
  table.instances[7] = InstanceInfo{7, "mug", true, {}, ""};
  table.instances[9] = InstanceInfo{9, "bowl", true, {}, ""};
  const LabelledCloud cloud = b->Finish(table);
  ASSERT_EQ(cloud.points.size(), 2u);
  EXPECT_NEAR(cloud.points[0].x(), -0.01, 1e-5);
  EXPECT_NEAR(cloud.points[1].x(), 0.01, 1e-5);
  EXPECT_NEAR(cloud.points[0].z(), 1.5, 1e-5);
  EXPECT_EQ(cloud.colors_bgr[0], cv::Vec3b(20, 30, 40));
  EXPECT_EQ(cloud.colors_bgr[1], cv::Vec3b(50, 50, 50));
  EXPECT_EQ(cloud.instances[0], 7);
  EXPECT_EQ(cloud.instances[1], 9);
  ASSERT_EQ(cloud.category_names, (std::vector<std::string>{"bowl", "mug"}));
  EXPECT_EQ(cloud.categories[0], 2);
  EXPECT_EQ(cloud.categories[1], 1);
}

TEST(DenseCloudTest, RejectsImagesThatDoNotFit) {
  StatusOr<DenseCloudBuilder> b = DenseCloudBuilder::Create({});
  ASSERT_TRUE(b.ok());
  RgbdImage img;
  img.depth = cv::Mat(2, 4, CV_32FC1, cv::Scalar(1.0f));
  img.color = cv::Mat(2, 4, CV_8UC3, cv::Scalar(0));
  Status s = b->Add(TinyCamera(), Rigid3d(), img, cv::Mat());
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("cam0"), std::string::npos) << s;
  EXPECT_FALSE(DenseCloudBuilder::Create({0.0, 1}).ok());
}

// The box room from two views: every wall point lands in the cloud with
// its wall's label, and the file reads back point for point.
TEST(DenseCloudTest, BoxRoomPlyRoundTrip) {
  const Rig rig = testing::TestRig();
  StatusOr<DenseCloudBuilder> b = DenseCloudBuilder::Create({0.05, 1});
  ASSERT_TRUE(b.ok());
  for (const Eigen::Vector3d& target :
       {Eigen::Vector3d(3, 0, 1.5), Eigen::Vector3d(0, 3, 1.5)}) {
    const RigFrame f = testing::RenderFrame(testing::BoxRoom(), rig,
                                            testing::Looking(target), 0);
    ASSERT_TRUE(b->Add(rig.cameras[0], *f.world_from_camera[0], f.images[0],
                       f.labels[0]->ids)
                    .ok());
  }
  const LabelledCloud cloud = b->Finish(testing::RoomInstances());
  ASSERT_GT(cloud.points.size(), 1000u);
  std::map<int32_t, int> per_id;
  int off_wall = 0;  // wall points off their plane (mixed corner voxels)
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    ++per_id[cloud.instances[i]];
    const Eigen::Vector3f& p = cloud.points[i];
    if (cloud.instances[i] == 3) off_wall += std::abs(p.x() - 3.0f) > 0.01f;
    if (cloud.instances[i] == 5) off_wall += std::abs(p.y() - 3.0f) > 0.01f;
  }
  EXPECT_GT(per_id[3], 100);
  EXPECT_GT(per_id[5], 100);
  EXPECT_LE(off_wall, (per_id[3] + per_id[5]) / 100);
  EXPECT_EQ(per_id.count(4), 0u);  // the -x wall is behind both views
  EXPECT_EQ(per_id.count(0), 0u);  // every rendered point is labelled

  const fs::path path =
      fs::temp_directory_path() /
      ("rir_dense_cloud_test_" + std::to_string(::getpid()) + ".ply");
  ASSERT_TRUE(WriteLabelledPly(path.string(), cloud).ok());
  StatusOr<LabelledCloud> back = ReadLabelledPly(path.string());
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->points.size(), cloud.points.size());
  EXPECT_EQ(back->category_names, cloud.category_names);
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    ASSERT_EQ(back->points[i], cloud.points[i]);
    ASSERT_EQ(back->colors_bgr[i], cloud.colors_bgr[i]);
    ASSERT_EQ(back->instances[i], cloud.instances[i]);
    ASSERT_EQ(back->categories[i], cloud.categories[i]);
  }
  // Cut short: the reader says how many bytes it expected.
  fs::resize_file(path, fs::file_size(path) - 5);
  Status s = ReadLabelledPly(path.string()).status();
  EXPECT_EQ(s.code(), StatusCode::kDataLoss) << s;
  EXPECT_NE(s.message().find(path.string()), std::string::npos) << s;
  fs::remove(path);
  s = ReadLabelledPly(path.string()).status();
  EXPECT_EQ(s.code(), StatusCode::kNotFound) << s;
}

}  // namespace
}  // namespace rir::place
