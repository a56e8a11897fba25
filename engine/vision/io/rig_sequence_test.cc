// Rig sequence writer + reader round trips, and the readers' errors on bad
// dataset folders built in a temp dir.
#include <gtest/gtest.h>

#include <filesystem>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/io_test_util.h"
#include "engine/vision/io/rig_sequence_writer.h"

namespace rir {
namespace {
namespace fs = std::filesystem;
using testing::Contains;
using testing::TempDir;

Rig TwoCameraRig() {
  Rig rig;
  for (int i = 0; i < 2; ++i) {
    Camera c;
    c.name = i == 0 ? "front" : "back";
    c.width = 32;
    c.height = 24;
    c.fx = c.fy = 30;
    c.cx = 15.5;
    c.cy = 11.5;
    c.base_from_camera = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(
                                     i * M_PI, Eigen::Vector3d::UnitZ())),
                                 Eigen::Vector3d(0, 0, 1.2));
    rig.cameras.push_back(c);
  }
  return rig;
}

RigFrame SyntheticFrame(const Rig& rig, int k) {
  RigFrame f;
  f.tick = 10 + 2 * k;  // the writer renumbers from 0
  f.timestamp_s = 0.1 * k;
  f.world_from_base = Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * k, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(0.3 * k, 0, 0));
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    RgbdImage image;
    image.camera_index = static_cast<int>(c);
    // Seeded per frame and camera: the same frame can be built again to
    // compare with what was read back.
    cv::RNG rng(1000 * k + c);
    image.color = cv::Mat(24, 32, CV_8UC3);
    rng.fill(image.color, cv::RNG::UNIFORM, 0, 256);
    image.depth = cv::Mat(24, 32, CV_32FC1);
    rng.fill(image.depth, cv::RNG::UNIFORM, 0.5, 4.0);
    image.depth.at<float>(3, 3) = 0;
    // Depth at the writer's 1 mm resolution, so the round trip is exact.
    image.depth.forEach<float>(
        [](float& d, const int*) { d = std::round(d * 1000) / 1000; });
    LabelMap labels{cv::Mat(24, 32, CV_32SC1, cv::Scalar(0))};
    labels.ids(cv::Rect(2, 2, 8, 8)).setTo(c + 1);
    f.images.push_back(image);
    f.labels.push_back(labels);
    f.world_from_camera.push_back(std::nullopt);
  }
  return f;
}

// `depth_tolerance_m`: 0 beyond float rounding for depth already on the
// writer's 1 mm grid, half a millimetre for depth that is not.
void ExpectSameImages(const RigFrame& a, const RigFrame& b,
                      double depth_tolerance_m = 0) {
  ASSERT_EQ(a.images.size(), b.images.size());
  for (size_t c = 0; c < a.images.size(); ++c) {
    EXPECT_EQ(cv::norm(a.images[c].color, b.images[c].color, cv::NORM_INF), 0);
    EXPECT_LE(cv::norm(a.images[c].depth, b.images[c].depth, cv::NORM_INF),
              depth_tolerance_m + 1e-6);
  }
}

TEST(RigSequence, MultiCameraRoundTripWithGroundTruth) {
  TempDir dir;
  const Rig rig = TwoCameraRig();
  Rig true_rig = rig;
  true_rig.cameras[1].base_from_camera.translation.x() = 0.01;
  InstanceTable table;
  table.instances[1] = {1, "mug", true, {1, 2, 3}, "static"};
  table.instances[2] = {2, "table", false, {4, 5, 6}, ""};
  {
    RigSequenceWriterOptions options;
    auto writer =
        RigSequenceWriter::Create(dir / "seq", rig, true_rig, options);
    ASSERT_TRUE(writer.ok()) << writer.status();
    ASSERT_TRUE((*writer)->WriteInstances(table).ok());
    for (int k = 0; k < 5; ++k) {
      ASSERT_TRUE((*writer)->Write(SyntheticFrame(rig, k)).ok());
    }
    ASSERT_TRUE((*writer)->Finish().ok());
  }
  EXPECT_TRUE(fs::exists(dir / "seq/front/color/000004.png"));
  EXPECT_TRUE(fs::exists(dir / "seq/labels/back/000004.png"));
  ASSERT_EQ(DetectDatasetFormat(dir / "seq").value(), "rig_sequence");
  auto reader = OpenDataset(dir / "seq", {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  const DatasetReader& r = **reader;
  EXPECT_EQ(r.num_frames(), 5);
  EXPECT_TRUE(r.ground_truth().poses);
  EXPECT_TRUE(r.ground_truth().labels);
  EXPECT_TRUE(r.ground_truth().instances);
  EXPECT_TRUE(r.ground_truth().true_rig);
  EXPECT_EQ(r.instances()->Find(1)->category, "mug");
  EXPECT_EQ(r.true_rig().cameras[1].base_from_camera.translation.x(), 0.01);
  for (int k = 0; k < 5; ++k) {
    const RigFrame want = SyntheticFrame(rig, k);
    StatusOr<RigFrame> got = r.ReadFrame(k);
    ASSERT_TRUE(got.ok()) << got.status();
    EXPECT_EQ(got->tick, k);
    EXPECT_NEAR(got->timestamp_s, want.timestamp_s, 1e-6);
    ExpectSameImages(want, *got);
    ASSERT_TRUE(got->world_from_base);
    EXPECT_LT(
        (got->world_from_base->translation - want.world_from_base->translation)
            .norm(),
        1e-8);
    ASSERT_TRUE(got->labels[1]);
    EXPECT_EQ(cv::norm(got->labels[1]->ids, want.labels[1]->ids, cv::NORM_INF),
              0);
    // Per-camera ground truth uses the true rig.
    const Rigid3d expected =
        *want.world_from_base * true_rig.cameras[1].base_from_camera;
    EXPECT_LT(
        (got->world_from_camera[1]->translation - expected.translation).norm(),
        1e-8);
  }
  DatasetOptions only_back;
  only_back.cameras = {"back"};
  only_back.stride = 2;
  auto back = OpenDataset(dir / "seq", only_back);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ((*back)->num_frames(), 3);
  EXPECT_EQ((*back)->rig().cameras.size(), 1u);
  const RigFrame f = (*back)->ReadFrame(1).value();
  EXPECT_EQ(f.images[0].camera_index, 0);
  EXPECT_EQ(cv::norm(f.images[0].color, SyntheticFrame(rig, 2).images[1].color,
                     cv::NORM_INF),
            0);
  // Refuses to overwrite by default.
  EXPECT_EQ(RigSequenceWriter::Create(dir / "seq", rig).status().code(),
            StatusCode::kAlreadyExists);
}

TEST(RigSequence, SevenScenesClipConvertsAndReadsBackIdentically) {
  const std::string src = testing::DataDir() + "/7scenes-redkitchen-a";
  if (testing::DataDir().empty() || !fs::exists(src)) {
    GTEST_SKIP() << "real data not found (RIR_DATA_DIR): " << src;
  }
  DatasetOptions clip;
  clip.first = 0;
  clip.last = 9;
  auto reader = OpenDataset(src, clip);
  ASSERT_TRUE(reader.ok()) << reader.status();
  TempDir dir;
  auto writer = RigSequenceWriter::Create(dir / "seq", (*reader)->rig());
  ASSERT_TRUE(writer.ok()) << writer.status();
  for (int64_t i = 0; i < (*reader)->num_frames(); ++i) {
    ASSERT_TRUE((*writer)->Write((*reader)->ReadFrame(i).value()).ok());
  }
  ASSERT_TRUE((*writer)->Finish().ok());
  auto copy = OpenDataset(dir / "seq", {});
  ASSERT_TRUE(copy.ok()) << copy.status();
  ASSERT_EQ((*copy)->num_frames(), 10);
  // The reader's colour camera (raw Kinect v1 depth registered to it).
  EXPECT_EQ((*copy)->rig().cameras[0].fx, 525.0);
  for (int64_t i = 0; i < 10; ++i) {
    const RigFrame a = (*reader)->ReadFrame(i).value();
    const RigFrame b = (*copy)->ReadFrame(i).value();
    EXPECT_NEAR(a.timestamp_s, b.timestamp_s, 1e-6);
    // The files hold whole millimetres, but the reader registers the depth
    // to the colour camera (engine/vision/geometry/depth_registration.h), which puts
    // it off the 1 mm grid; the rig sequence stores 1 mm, so the round trip
    // is exact up to half a millimetre.
    ExpectSameImages(a, b, 0.0005);
    ASSERT_TRUE(b.world_from_base);
    EXPECT_LT((a.world_from_base->translation - b.world_from_base->translation)
                  .norm(),
              1e-8);
    EXPECT_LT(RotationDistanceDeg(*a.world_from_base, *b.world_from_base),
              1e-5);
  }
}

class BadInput : public ::testing::Test {
 protected:
  void WriteSequence(int frames) {
    auto writer = RigSequenceWriter::Create(dir_ / "seq", TwoCameraRig());
    ASSERT_TRUE(writer.ok()) << writer.status();
    for (int k = 0; k < frames; ++k) {
      ASSERT_TRUE((*writer)->Write(SyntheticFrame(TwoCameraRig(), k)).ok());
    }
    ASSERT_TRUE((*writer)->Finish().ok());
  }
  std::string Error(const std::string& path,
                    const std::string& format = "auto") {
    auto reader = OpenDataset(path, {}, format);
    return reader.ok() ? "opened" : reader.status().ToString();
  }
  TempDir dir_;
};

TEST_F(BadInput, EmptySequence) {
  WriteSequence(0);
  EXPECT_TRUE(Contains(Error(dir_ / "seq"), "the sequence is empty"));
  fs::create_directories(dir_ / "ff");
  testing::WriteText(dir_ / "ff/camera-intrinsics.txt",
                     "1 0 0\n0 1 0\n0 0 1\n");
  EXPECT_TRUE(Contains(Error(dir_ / "ff", "frame_folder"), "empty"));
}

TEST_F(BadInput, MissingFramesTxtAndNonMonotonicTicks) {
  WriteSequence(2);
  testing::WriteText(dir_ / "seq/frames.txt", "0 0.0\n1 0.5\n2 0.4\n");
  const std::string err = Error(dir_ / "seq");
  EXPECT_TRUE(Contains(err, "frames.txt:3:")) << err;
  EXPECT_TRUE(Contains(err, "increase strictly")) << err;
  fs::remove(dir_ / "seq/frames.txt");
  EXPECT_TRUE(Contains(Error(dir_ / "seq"), "missing frames.txt"));
}

TEST_F(BadInput, TruncatedAndWrongSizeImagesInASequence) {
  WriteSequence(2);
  // Cut short after opening (opening refuses a truncated file,
  // rig_sequence_atomic_test.cc): ReadFrame checks again.
  auto reader = OpenDataset(dir_ / "seq", {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  const std::string color = dir_ / "seq/back/color/000001.png";
  const std::string bytes = ReadImageBytes(color).value();
  testing::WriteText(color, bytes.substr(0, bytes.size() - 30));
  StatusOr<RigFrame> frame = (*reader)->ReadFrame(1);
  ASSERT_FALSE(frame.ok());
  EXPECT_EQ(frame.status().code(), StatusCode::kDataLoss);
  EXPECT_TRUE(Contains(frame.status().ToString(), "back/color/000001.png"));
  EXPECT_TRUE(Contains(frame.status().ToString(), "frame 1")) << frame.status();
  ASSERT_TRUE(WriteDepthImage(dir_ / "seq/front/depth/000000.png",
                              cv::Mat(10, 10, CV_32FC1, cv::Scalar(1.0f)),
                              1000.0)
                  .ok());
  frame = (*reader)->ReadFrame(0);
  ASSERT_FALSE(frame.ok());
  EXPECT_TRUE(Contains(frame.status().ToString(), "10x10, expected 32x24"))
      << frame.status();
}

TEST_F(BadInput, FrameFolderPoseWithThreeRows) {
  fs::create_directories(dir_ / "ff");
  testing::WriteText(dir_ / "ff/camera-intrinsics.txt",
                     "585 0 320\n0 585 240\n0 0 1\n");
  cv::Mat color(24, 32, CV_8UC3, cv::Scalar(1, 2, 3));
  ASSERT_TRUE(WriteColorImage(dir_ / "ff/frame-000000.color.png", color).ok());
  testing::WriteText(dir_ / "ff/frame-000000.pose.txt",
                     "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  const std::string err = Error(dir_ / "ff");
  EXPECT_TRUE(Contains(err, "frame-000000.pose.txt")) << err;
  EXPECT_TRUE(Contains(err, "found 3 rows")) << err;
}

TEST_F(BadInput, TumMissingRgbTxtAndBadTimestamps) {
  fs::create_directories(dir_ / "tum");
  testing::WriteText(dir_ / "tum/depth.txt", "1.0 depth/1.png\n");
  std::string err = Error(dir_ / "tum");
  EXPECT_TRUE(Contains(err, "missing rgb.txt")) << err;
  testing::WriteText(dir_ / "tum/rgb.txt",
                     "# color images\n1.0 rgb/1.png\n0.9 rgb/2.png\n");
  err = Error(dir_ / "tum");
  EXPECT_TRUE(Contains(err, "rgb.txt:3:")) << err;
  EXPECT_TRUE(Contains(err, "increase strictly")) << err;
}

TEST(TumReader, AssociatesNearestDepthAndInterpolatesGroundTruth) {
  TempDir dir;
  const std::string root = dir / "tum";
  fs::create_directories(root + "/rgb");
  std::string rgb = "# timestamp filename\n", depth = "# depth\n";
  for (int k = 0; k < 4; ++k) {
    const double t_rgb = 100.0 + k * 0.1, t_depth = t_rgb + 0.007;
    cv::Mat color(24, 32, CV_8UC3, cv::Scalar(k, 0, 0));
    cv::Mat d(24, 32, CV_32FC1, cv::Scalar(1.0 + k));
    char name[64];
    std::snprintf(name, sizeof(name), "rgb/%.6f.png", t_rgb);
    ASSERT_TRUE(WriteColorImage(root + "/" + name, color).ok());
    rgb += std::to_string(t_rgb) + " " + name + "\n";
    std::snprintf(name, sizeof(name), "depth/%.6f.png", t_depth);
    ASSERT_TRUE(WriteDepthImage(root + "/" + name, d, 5000.0).ok());
    depth += std::to_string(t_depth) + " " + name + "\n";
  }
  testing::WriteText(root + "/rgb.txt", rgb);
  testing::WriteText(root + "/depth.txt", depth);
  // Ground truth at 25 Hz, x = 10 * (t - 99.99), between the rgb stamps.
  std::string gt = "# timestamp tx ty tz qx qy qz qw\n";
  for (int j = 0; j < 20; ++j) {
    const double t = 99.99 + 0.04 * j;
    gt += std::to_string(t) + " " + std::to_string(10 * (t - 99.99)) +
          " 0 0 0 0 0 1\n";
  }
  testing::WriteText(root + "/groundtruth.txt", gt);
  auto reader = OpenDataset(root, {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->format(), "tum");
  ASSERT_EQ((*reader)->num_frames(), 4);
  EXPECT_EQ((*reader)->rig().depth_png_scale, 5000.0);
  EXPECT_EQ((*reader)->rig().cameras[0].fx, 525.0);
  const RigFrame f = (*reader)->ReadFrame(2).value();
  EXPECT_NEAR(f.timestamp_s, 100.2, 1e-9);
  EXPECT_NEAR(f.images[0].depth.at<float>(5, 5), 3.0, 1e-4);  // /5000
  EXPECT_EQ(f.images[0].color.at<cv::Vec3b>(0, 0)[0], 2);
  ASSERT_TRUE(f.world_from_base);
  EXPECT_NEAR(f.world_from_base->translation.x(), 10 * (100.2 - 99.99), 1e-5);
  // No pose far outside the ground truth's time span.
  testing::WriteText(root + "/groundtruth.txt", "0.0 0 0 0 0 0 0 1\n");
  auto sparse = OpenDataset(root, {});
  ASSERT_TRUE(sparse.ok()) << sparse.status();
  EXPECT_FALSE((*sparse)->ReadFrame(0).value().world_from_base);
}

TEST(TumReader, RealSampleDepthScale) {
  const std::string path = testing::DataDir() + "/open3d-rgbd-formats";
  if (testing::DataDir().empty() || !fs::exists(path)) {
    GTEST_SKIP() << "real data not found (RIR_DATA_DIR): " << path;
  }
  TempDir dir;
  fs::create_directories(dir / "tum");
  fs::copy_file(path + "/TUM_color.png", dir / "tum/c.png");
  fs::copy_file(path + "/TUM_depth.png", dir / "tum/d.png");
  testing::WriteText(dir / "tum/rgb.txt", "5.00 c.png\n");
  testing::WriteText(dir / "tum/depth.txt", "5.01 d.png\n");
  auto reader = OpenDataset(dir / "tum", {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  const RigFrame f = (*reader)->ReadFrame(0).value();
  double mn = 0, mx = 0;
  cv::minMaxLoc(f.images[0].depth, &mn, &mx, nullptr, nullptr,
                f.images[0].depth > 0);
  // A desk scene: 46655 / 5000 = 9.3 m at most, not 46 m or 9 km.
  EXPECT_GT(mn, 0.2);
  EXPECT_LT(mx, 9.5);
  EXPECT_FALSE((*reader)->ground_truth().poses);
}

}  // namespace
}  // namespace rir
