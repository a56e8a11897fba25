// Readers on the real samples in $RIR_DATA_DIR (../shared/data/real): frame
// counts, intrinsics, units, ground truth, and a geometric check per
// dataset that fails on wrong depth units, decoding or pose direction.
#include "engine/vision/io/dataset.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <set>

#include "engine/vision/io/image_io.h"
#include "engine/vision/geometry/warp.h"

namespace rir {
namespace {

std::string DataDir() {
  const char* dir = std::getenv("RIR_DATA_DIR");
  return dir ? dir : "";
}

#define REQUIRE_DATA(sub)                                         \
  const std::string data_path = DataDir() + "/" + (sub);          \
  if (DataDir().empty() || !std::filesystem::exists(data_path)) { \
    GTEST_SKIP() << "real data not found: set RIR_DATA_DIR to "   \
                    "shared/data/real (looked for "               \
                 << data_path << ")";                             \
  }

// Fraction of pixels valid in both the warped source depth and the target
// depth whose depths agree within 5 %; `overlap` gets their number.
double DepthAgreement(const DatasetReader& reader, const RigFrame& source,
                      const RigFrame& target, int* overlap) {
  const Camera& cam = reader.rig().cameras[0];
  StatusOr<WarpResult> warped =
      WarpRgbd(cam, *WorldFromCamera(source, reader.rig(), 0), source.images[0],
               nullptr, cam, *WorldFromCamera(target, reader.rig(), 0));
  EXPECT_TRUE(warped.ok()) << warped.status();
  if (!warped.ok()) return 0;
  const cv::Mat& target_depth = target.images[0].depth;
  int both = 0, agree = 0;
  for (int r = 0; r < target_depth.rows; ++r) {
    for (int c = 0; c < target_depth.cols; ++c) {
      const float d_warp = warped->depth_m.at<float>(r, c);
      const float d_target = target_depth.at<float>(r, c);
      if (d_warp <= 0 || d_target <= 0) continue;
      ++both;
      if (std::abs(d_warp - d_target) <= 0.05 * d_target) ++agree;
    }
  }
  *overlap = both;
  return both ? static_cast<double>(agree) / both : 0.0;
}

// Index of the selected frame with dataset number `number` (frame folders
// keep their file numbers: timestamp = number / 30).
int64_t FrameWithNumber(const DatasetReader& reader, int64_t number) {
  for (int64_t i = 0; i < reader.num_frames(); ++i) {
    if (std::abs(reader.timestamp_s(i) * 30.0 - number) < 1e-6) return i;
  }
  return -1;
}

void ExpectDepthRange(const cv::Mat& depth, double lo_m, double hi_m) {
  ASSERT_EQ(depth.type(), CV_32FC1);
  double mn = 0, mx = 0;
  cv::minMaxLoc(depth, &mn, &mx, nullptr, nullptr, depth > 0);
  EXPECT_GE(mn, lo_m);
  EXPECT_LE(mx, hi_m);
  EXPECT_GT(cv::countNonZero(depth), depth.total() / 5);
}

TEST(FrameFolderReader, SevenScenes) {
  REQUIRE_DATA("7scenes-redkitchen-a");
  ASSERT_EQ(DetectDatasetFormat(data_path).value(), "frame_folder");
  auto reader = OpenDataset(data_path, {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  const DatasetReader& r = **reader;
  EXPECT_EQ(r.num_frames(), 50);
  ASSERT_EQ(r.rig().cameras.size(), 1u);
  const Camera& cam = r.rig().cameras[0];
  // Raw Kinect v1 frames are read as the colour camera (depth registered to
  // it), not with the file's depth-camera intrinsics (585).
  EXPECT_DOUBLE_EQ(cam.fx, 525.0);
  EXPECT_DOUBLE_EQ(cam.cy, 240.0);
  EXPECT_EQ(cam.width, 640);
  EXPECT_TRUE(r.ground_truth().poses);
  EXPECT_FALSE(r.ground_truth().labels);
  StatusOr<RigFrame> frame = r.ReadFrame(0);
  ASSERT_TRUE(frame.ok()) << frame.status();
  EXPECT_EQ(frame->tick, 0);
  EXPECT_NEAR(frame->timestamp_s, 8.0 / 30.0, 1e-9);
  EXPECT_EQ(frame->images[0].color.type(), CV_8UC3);
  // A kitchen seen by a Kinect: metres, not millimetres.
  ExpectDepthRange(frame->images[0].depth, 0.3, 6.0);
  // frame-000008.pose.txt translation, camera-to-world, of the depth
  // camera; the colour camera is 2.5 cm along its x axis (first column; the
  // file's rotation is orthonormalised on reading, hence 1e-5).
  ASSERT_TRUE(frame->world_from_base);
  EXPECT_NEAR(frame->world_from_base->translation.x(),
              -0.34287909 + 0.025 * 0.90709007, 1e-5);
  EXPECT_NEAR(frame->world_from_base->translation.z(),
              0.29991144 + 0.025 * 0.31848383, 1e-5);
}

TEST(FrameFolderReader, SevenScenesDepthWarpsOntoLaterFrame) {
  REQUIRE_DATA("7scenes-redkitchen-a");
  auto reader = OpenDataset(data_path, {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  const int64_t a = FrameWithNumber(**reader, 8),
                b = FrameWithNumber(**reader, 20);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  RigFrame fa = (*reader)->ReadFrame(a).value();
  RigFrame fb = (*reader)->ReadFrame(b).value();
  int overlap = 0;
  const double agree = DepthAgreement(**reader, fa, fb, &overlap);
  EXPECT_GT(overlap, 50000);
  EXPECT_GT(agree, 0.8) << "overlap " << overlap;
  // The same check with the pose direction flipped must fail: the test
  // really depends on camera-to-world being read the right way round.
  fa.world_from_base = fa.world_from_base->Inverse();
  fa.world_from_camera[0] = fa.world_from_base;
  fb.world_from_base = fb.world_from_base->Inverse();
  fb.world_from_camera[0] = fb.world_from_base;
  const double flipped = DepthAgreement(**reader, fa, fb, &overlap);
  EXPECT_LT(flipped, agree - 0.2) << "agreement " << agree;
  std::cout << "7-Scenes 8 -> 20: agreement " << agree << ", with inverted "
            << "poses " << flipped << "\n";
}

TEST(FrameFolderReader, Sun3dFindsIntrinsicsInParentAndWarps) {
  REQUIRE_DATA("sun3d-office-3dmatch/fragment-1");
  auto reader = OpenDataset(data_path, {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->num_frames(), 50);
  EXPECT_NEAR((*reader)->rig().cameras[0].fx, 570.342205, 1e-6);
  const int64_t a = FrameWithNumber(**reader, 935),
                b = FrameWithNumber(**reader, 950);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  const RigFrame fa = (*reader)->ReadFrame(a).value();
  const RigFrame fb = (*reader)->ReadFrame(b).value();
  ExpectDepthRange(fa.images[0].depth, 0.3, 6.0);
  int overlap = 0;
  EXPECT_GT(DepthAgreement(**reader, fa, fb, &overlap), 0.8)
      << "overlap " << overlap;
  EXPECT_GT(overlap, 50000);
}

TEST(ApcReader, ReadsViewsDecodesDepthAndLabels) {
  REQUIRE_DATA("apc2016-shelf-scene0000/scene-0000");
  ASSERT_EQ(DetectDatasetFormat(data_path).value(), "apc");
  auto reader = OpenDataset(data_path, {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  const DatasetReader& r = **reader;
  EXPECT_EQ(r.num_frames(), 10);
  EXPECT_NEAR(r.rig().cameras[0].fx, 615.195190, 1e-5);
  EXPECT_NEAR(r.rig().cameras[0].cx, 298.442688, 1e-5);
  EXPECT_TRUE(r.ground_truth().poses);
  EXPECT_TRUE(r.ground_truth().labels);
  ASSERT_TRUE(r.instances().has_value());
  std::set<std::string> names;
  for (const auto& [id, info] : r.instances()->instances) {
    names.insert(info.category);
  }
  EXPECT_EQ(names, (std::set<std::string>{
                       "creativity_chenille_stems", "i_am_a_bunny_book",
                       "kleenex_tissue_box", "laugh_out_loud_joke_book"}));
  std::set<int32_t> ids_seen;
  for (int64_t i = 0; i < r.num_frames(); ++i) {
    StatusOr<RigFrame> frame = r.ReadFrame(i);
    ASSERT_TRUE(frame.ok()) << frame.status();
    ASSERT_TRUE(frame->labels[0]);
    const cv::Mat& ids = frame->labels[0]->ids;
    for (auto it = ids.begin<int32_t>(); it != ids.end<int32_t>(); ++it) {
      ids_seen.insert(*it);
    }
  }
  EXPECT_EQ(ids_seen, (std::set<int32_t>{0, 1, 2, 3, 4}));
  // A shelf bin at arm's length: decoded depth in metres near 0.3..1.5 m.
  const RigFrame f0 = r.ReadFrame(0).value();
  ExpectDepthRange(f0.images[0].depth, 0.05, 3.0);
}

TEST(ApcReader, LabelsOffSkipsOnlyTheLabelMaps) {
  REQUIRE_DATA("apc2016-shelf-scene0000/scene-0000");
  DatasetOptions options;
  options.labels = false;
  auto without = OpenDataset(data_path, options);
  auto with = OpenDataset(data_path, {});
  ASSERT_TRUE(without.ok()) << without.status();
  ASSERT_TRUE(with.ok()) << with.status();
  // The dataset still says it has labels; the frames just do not carry them.
  EXPECT_TRUE((*without)->ground_truth().labels);
  const RigFrame a = (*without)->ReadFrame(3).value();
  const RigFrame b = (*with)->ReadFrame(3).value();
  ASSERT_EQ(a.labels.size(), 1u);
  EXPECT_FALSE(a.labels[0].has_value());
  ASSERT_TRUE(b.labels[0].has_value());
  EXPECT_EQ(cv::norm(a.images[0].color, b.images[0].color, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.images[0].depth, b.images[0].depth, cv::NORM_INF), 0);
}

TEST(ApcReader, DepthWarpsFromView0ToView2OnlyWithBitRotation) {
  REQUIRE_DATA("apc2016-shelf-scene0000/scene-0000");
  auto reader = OpenDataset(data_path, {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  RigFrame f0 = (*reader)->ReadFrame(0).value();
  const RigFrame f2 = (*reader)->ReadFrame(2).value();
  int overlap = 0;
  const double agree = DepthAgreement(**reader, f0, f2, &overlap);
  EXPECT_GT(overlap, 10000);
  EXPECT_GT(agree, 0.8) << "overlap " << overlap;
  // Reading the PNG as plain 1/10000 m units (no bit rotation) must fail
  // the same check.
  RigFrame raw0 = f0, raw2 = f2;
  raw0.images[0].depth =
      ReadDepthImage(data_path + "/frame-000000.depth.png", 10000.0).value();
  raw2.images[0].depth =
      ReadDepthImage(data_path + "/frame-000002.depth.png", 10000.0).value();
  const double undecoded = DepthAgreement(**reader, raw0, raw2, &overlap);
  EXPECT_LT(undecoded, 0.5) << "agreement with decoding " << agree;
}

TEST(IclReader, ReadsLivingRoomWithOpen3dTrajectory) {
  REQUIRE_DATA("icl-nuim-livingroom1-open3d");
  ASSERT_EQ(DetectDatasetFormat(data_path).value(), "icl");
  auto reader = OpenDataset(data_path, {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->num_frames(), 50);
  EXPECT_DOUBLE_EQ((*reader)->rig().cameras[0].fx, 525.0);
  EXPECT_DOUBLE_EQ((*reader)->rig().cameras[0].cx, 319.5);
  EXPECT_TRUE((*reader)->ground_truth().poses);
  EXPECT_FALSE((*reader)->ground_truth().note.empty());
  const RigFrame f0 = (*reader)->ReadFrame(0).value();
  ExpectDepthRange(f0.images[0].depth, 0.3, 6.0);
  ASSERT_TRUE(f0.world_from_base);
  EXPECT_LT(f0.world_from_base->translation.norm(), 1e-6);  // log entry 0
}

TEST(DatasetSelection, FirstLastStrideAndCameras) {
  REQUIRE_DATA("7scenes-redkitchen-a");
  DatasetOptions options;
  options.first = 2;
  options.last = 20;
  options.stride = 5;
  auto reader = OpenDataset(data_path, options);
  ASSERT_TRUE(reader.ok()) << reader.status();
  ASSERT_EQ((*reader)->num_frames(), 4);  // 2, 7, 12, 17
  EXPECT_EQ((*reader)->dataset_index(3), 17);
  EXPECT_EQ((*reader)->ReadFrame(3).value().tick, 3);
  EXPECT_FALSE((*reader)->ReadFrame(4).ok());
  options = {};
  options.cameras = {"left"};
  auto bad = OpenDataset(data_path, options);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().ToString().find("no camera 'left'"), std::string::npos)
      << bad.status();
  options = {};
  options.first = 60;
  EXPECT_EQ(OpenDataset(data_path, options).status().code(),
            StatusCode::kOutOfRange);
}

TEST(DetectDatasetFormat, MissingFolderIsNotFound) {
  StatusOr<std::string> format = DetectDatasetFormat("/nonexistent/dataset");
  ASSERT_FALSE(format.ok());
  EXPECT_EQ(format.status().code(), StatusCode::kNotFound);
  EXPECT_NE(format.status().ToString().find("/nonexistent/dataset"),
            std::string::npos);
  auto reader = OpenDataset("/nonexistent/dataset", {}, "frame_folder");
  EXPECT_EQ(reader.status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace rir
