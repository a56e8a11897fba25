// `rir info` and `rir convert`, run as child processes on every real dataset
// sample in $RIR_DATA_DIR (../shared/data/real): info names the format,
// cameras, frame count and ground truth; convert writes a rig sequence
// whose frames read back identical to the source's; bad input gives the
// documented exit code and a message naming the path and the problem.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/vision/io/dataset.h"
#include "tests/cli/cli_runner.h"

namespace rir::cli_test {
namespace {

namespace fs = std::filesystem;

bool Contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

std::string DataDir() {
  const char* dir = std::getenv("RIR_DATA_DIR");
  return dir ? dir : "";
}

#define REQUIRE_DATA(sub)                                       \
  const std::string data_path = DataDir() + "/" + (sub);        \
  if (DataDir().empty() || !fs::exists(data_path)) {            \
    GTEST_SKIP() << "real data not found: set RIR_DATA_DIR to " \
                    "shared/data/real (looked for "             \
                 << data_path << ")";                           \
  }

// What `rir info` must say about one sample (from the data README).
struct Sample {
  std::string folder;
  std::string format;
  int frames;
  std::string camera_line;   // start of the camera's line
  std::string ground_truth;  // the "ground truth:" value
  // How far converted depth may differ: 0 when the reader serves the stored
  // integers; half a step of the writer's PNG scale (1 mm) when the reader
  // resamples depth (7-Scenes: registered to the colour camera, off the grid).
  double depth_tolerance_m = 0;
};

const Sample kSamples[] = {
    {"7scenes-redkitchen-a", "frame_folder", 50,
     "  cam0       640x480 fx 525.000 fy 525.000 cx 320.000 cy 240.000",
     "poses", 0.0005},
    {"apc2016-shelf-scene0000/scene-0000", "apc", 10,
     "  cam0       640x480 fx 615.195 fy 615.195", "poses, labels, instances"},
    {"sun3d-office-3dmatch/fragment-1", "frame_folder", 50,
     "  cam0       640x480 fx 570.342 fy 570.342 cx 320.000 cy 240.000",
     "poses"},
    {"icl-nuim-livingroom1-open3d", "icl", 50,
     "  cam0       640x480 fx 525.000 fy 525.000 cx 319.500 cy 239.500",
     "poses"},
};

class CliDatasetTest : public ::testing::TestWithParam<Sample> {
 protected:
  void SetUp() override { dir_ = MakeTempDir("rir_cli_dataset_test_"); }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string dir_;
};

TEST_P(CliDatasetTest, InfoPrintsFormatCamerasFramesAndGroundTruth) {
  const Sample& sample = GetParam();
  REQUIRE_DATA(sample.folder);
  const RunResult r = RunRir({"info", data_path});
  ASSERT_EQ(r.exit_code, 0) << r.command << "\n" << r.err;
  EXPECT_TRUE(Contains(r.out, "format:       " + sample.format + "\n"))
      << r.out;
  EXPECT_TRUE(
      Contains(r.out, "frames:       " + std::to_string(sample.frames) + "\n"))
      << r.out;
  EXPECT_TRUE(Contains(r.out, "cameras:      1\n" + sample.camera_line))
      << r.out;
  EXPECT_TRUE(Contains(r.out, "ground truth: " + sample.ground_truth + "\n"))
      << r.out;
  // The duration follows the timestamps: (frames - 1) / 30 s for all four.
  char duration[64];
  std::snprintf(duration, sizeof(duration), "duration:     %.3f s",
                (sample.frames - 1) / 30.0);
  EXPECT_TRUE(Contains(r.out, duration)) << r.out;
}

// Rig-sequence frames equal the source's: colour bytes, depth (the writer
// keeps the source's PNG scale, so stored integers round-trip exactly;
// resampled depth within `depth_tolerance_m`), timestamps, ground-truth
// poses and labels.
void ExpectSameFrames(const DatasetReader& src, const DatasetReader& dst,
                      double depth_tolerance_m) {
  ASSERT_EQ(dst.num_frames(), src.num_frames());
  ASSERT_EQ(dst.rig().cameras.size(), 1u);
  const Camera& a = src.rig().cameras[0];
  const Camera& b = dst.rig().cameras[0];
  EXPECT_EQ(b.width, a.width);
  EXPECT_EQ(b.height, a.height);
  EXPECT_NEAR(b.fx, a.fx, 1e-9);
  EXPECT_NEAR(b.cy, a.cy, 1e-9);
  EXPECT_EQ(dst.ground_truth().poses, src.ground_truth().poses);
  EXPECT_EQ(dst.ground_truth().labels, src.ground_truth().labels);
  for (int64_t i = 0; i < src.num_frames(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    StatusOr<RigFrame> fa = src.ReadFrame(i);
    StatusOr<RigFrame> fb = dst.ReadFrame(i);
    ASSERT_TRUE(fa.ok()) << fa.status();
    ASSERT_TRUE(fb.ok()) << fb.status();
    EXPECT_NEAR(fb->timestamp_s, fa->timestamp_s, 1e-6);
    const RgbdImage& ia = fa->images[0];
    const RgbdImage& ib = fb->images[0];
    ASSERT_EQ(ib.color.size(), ia.color.size());
    ASSERT_EQ(ib.color.type(), ia.color.type());
    EXPECT_EQ(cv::norm(ia.color, ib.color, cv::NORM_INF), 0.0);
    ASSERT_EQ(ib.depth.type(), CV_32FC1);
    if (depth_tolerance_m == 0) {
      EXPECT_EQ(cv::norm(ia.depth, ib.depth, cv::NORM_INF), 0.0);
    } else {
      EXPECT_LE(cv::norm(ia.depth, ib.depth, cv::NORM_INF),
                depth_tolerance_m + 1e-6);
    }
    ASSERT_EQ(fb->world_from_base.has_value(), fa->world_from_base.has_value());
    if (fa->world_from_base) {
      const Rigid3d delta =
          fa->world_from_base->Inverse() * *fb->world_from_base;
      EXPECT_LT(delta.translation.norm(), 1e-6);
      EXPECT_LT(delta.rotation.angularDistance(Eigen::Quaterniond::Identity()),
                1e-6);
    }
    ASSERT_EQ(fb->labels.size(), fa->labels.size());
    for (size_t c = 0; c < fa->labels.size(); ++c) {
      ASSERT_EQ(fb->labels[c].has_value(), fa->labels[c].has_value());
      if (fa->labels[c]) {
        EXPECT_EQ(
            cv::norm(fa->labels[c]->ids, fb->labels[c]->ids, cv::NORM_INF),
            0.0);
      }
    }
  }
}

TEST_P(CliDatasetTest, ConvertWritesARigSequenceThatReadsBackIdentical) {
  const Sample& sample = GetParam();
  REQUIRE_DATA(sample.folder);
  const std::string out = dir_ + "/converted";
  const RunResult r = RunRir({"convert", "--quiet", data_path, out});
  ASSERT_EQ(r.exit_code, 0) << r.command << "\n" << r.err;
  EXPECT_TRUE(Contains(r.out, "wrote " + std::to_string(sample.frames) +
                                  " frames (" + sample.format +
                                  ", 1 camera) to " + out))
      << r.out;
  const RunResult info = RunRir({"info", out});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_TRUE(Contains(info.out, "format:       rig_sequence\n")) << info.out;
  auto src = OpenDataset(data_path, {});
  auto dst = OpenDataset(out, {}, "rig_sequence");
  ASSERT_TRUE(src.ok()) << src.status();
  ASSERT_TRUE(dst.ok()) << dst.status();
  ExpectSameFrames(**src, **dst, sample.depth_tolerance_m);
  if ((*src)->instances()) {
    ASSERT_TRUE((*dst)->instances().has_value());
    EXPECT_EQ((*dst)->instances()->instances.size(),
              (*src)->instances()->instances.size());
    for (const auto& [id, inst] : (*src)->instances()->instances) {
      EXPECT_EQ((*dst)->instances()->instances.at(id).category, inst.category);
    }
  }
  // Without --overwrite an existing rig sequence is kept, and said so.
  const RunResult again = RunRir({"convert", "--quiet", data_path, out});
  EXPECT_EQ(again.exit_code, 1) << again.out;
  EXPECT_TRUE(Contains(again.err, out)) << again.err;
}

INSTANTIATE_TEST_SUITE_P(RealSamples, CliDatasetTest,
                         ::testing::ValuesIn(kSamples),
                         [](const ::testing::TestParamInfo<Sample>& info) {
                           std::string name = info.param.format + "_" +
                                              std::to_string(info.index);
                           return name;
                         });

class CliDatasetBadInput : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = MakeTempDir("rir_cli_dataset_bad_"); }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string dir_;
};

TEST_F(CliDatasetBadInput, MissingFolderIsAUsageError) {
  const std::string missing = dir_ + "/no_such_dataset";
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"info", missing},
        std::vector<std::string>{"convert", missing, dir_ + "/out"}}) {
    const RunResult r = RunRir(args);
    EXPECT_EQ(r.exit_code, 2) << r.command;
    EXPECT_TRUE(Contains(r.err, missing + ": no such dataset folder")) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_FALSE(fs::exists(dir_ + "/out"));
}

TEST_F(CliDatasetBadInput, UnknownFormatSaysWhatWasLookedFor) {
  // A folder of files no reader knows.
  WriteFileOrDie(dir_ + "/notes.txt", "not a dataset\n");
  const RunResult r = RunRir({"info", dir_});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.err, dir_ + ": not a known dataset folder")) << r.err;
  EXPECT_TRUE(Contains(r.err, "rgb.txt [TUM]")) << r.err;
  const RunResult c = RunRir({"convert", dir_, dir_ + "/out"});
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_TRUE(Contains(c.err, "not a known dataset folder")) << c.err;
  EXPECT_FALSE(fs::exists(dir_ + "/out"));
  // A format that does not exist, and one that does not fit the folder.
  const RunResult f = RunRir({"info", "--format", "kinect", dir_});
  EXPECT_EQ(f.exit_code, 1);
  EXPECT_TRUE(Contains(f.err, "unknown dataset format 'kinect'")) << f.err;
  // A missing index file is a missing input (exit 2, like a missing
  // folder); the message names it.
  const RunResult t = RunRir({"info", "--format", "tum", dir_});
  EXPECT_EQ(t.exit_code, 2);
  EXPECT_TRUE(Contains(t.err, dir_ + "/rgb.txt")) << t.err;
}

TEST_F(CliDatasetBadInput, RealFoldersOfUnreadFormatsAreRejectedClearly) {
  // mOSD (PCD clouds) is in the data but is not a dataset folder we read.
  REQUIRE_DATA("mosd-pcl-labeled");
  const RunResult r = RunRir({"info", data_path});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(Contains(r.err, data_path + ": not a known dataset folder"))
      << r.err;
}

TEST_F(CliDatasetBadInput, ConvertSelectionAndBadNumbers) {
  REQUIRE_DATA("7scenes-redkitchen-a");
  const std::string out = dir_ + "/clip";
  const RunResult r = RunRir({"convert", "--quiet", "--first", "2", "--last",
                              "20", "--stride", "5", data_path, out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "wrote 4 frames")) << r.out;
  DatasetOptions options;
  options.first = 2;
  options.last = 20;
  options.stride = 5;
  auto src = OpenDataset(data_path, options);
  auto dst = OpenDataset(out, {});
  ASSERT_TRUE(src.ok()) << src.status();
  ASSERT_TRUE(dst.ok()) << dst.status();
  ExpectSameFrames(**src, **dst, kSamples[0].depth_tolerance_m);
  const RunResult bad = RunRir({"convert", "--first", "two", data_path, out});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(Contains(bad.err, "--first, --last and --stride take integers"))
      << bad.err;
  const RunResult range =
      RunRir({"convert", "--first", "60", data_path, dir_ + "/none"});
  EXPECT_EQ(range.exit_code, 1);
  EXPECT_TRUE(Contains(range.err, data_path)) << range.err;
}

// --label-rest gives APC's unlabelled shelf one unmovable instance after
// the four objects, keeps the objects' labels, and leaves out the gripper
// (depth nearer than --rest-min-depth-m); bad values are usage errors.
TEST_F(CliDatasetBadInput, ConvertLabelRestLabelsTheStructure) {
  REQUIRE_DATA("apc2016-shelf-scene0000/scene-0000");
  const std::string out = dir_ + "/apc";
  const RunResult r =
      RunRir({"convert", "--quiet", "--last", "0", "--label-rest", "shelf",
              "--rest-min-depth-m", "0.2", data_path, out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  DatasetOptions first;
  first.last = 0;
  auto src = OpenDataset(data_path, first);
  auto dst = OpenDataset(out, {});
  ASSERT_TRUE(src.ok()) << src.status();
  ASSERT_TRUE(dst.ok()) << dst.status();
  ASSERT_TRUE((*dst)->instances().has_value());
  const InstanceInfo* shelf = (*dst)->instances()->Find(5);
  ASSERT_NE(shelf, nullptr);
  EXPECT_EQ(shelf->category, "shelf");
  EXPECT_FALSE(shelf->movable);
  auto a = (*src)->ReadFrame(0);
  auto b = (*dst)->ReadFrame(0);
  ASSERT_TRUE(a.ok() && b.ok());
  const cv::Mat& before = a->labels[0]->ids;
  const cv::Mat& after = b->labels[0]->ids;
  const cv::Mat& depth = a->images[0].depth;
  int64_t objects_kept = 0, objects = 0, shelf_px = 0, near_labelled = 0;
  int64_t near = 0;
  for (int v = 0; v < before.rows; ++v) {
    for (int u = 0; u < before.cols; ++u) {
      const int32_t l0 = before.at<int32_t>(v, u), l1 = after.at<int32_t>(v, u);
      const float d = depth.at<float>(v, u);
      if (l0 != 0) {
        ++objects;
        objects_kept += l1 == l0;
      } else if (d > 0.0f && d < 0.2f) {
        ++near;
        near_labelled += l1 != 0;
      } else {
        shelf_px += l1 == 5;
      }
    }
  }
  EXPECT_EQ(objects_kept, objects);
  EXPECT_GT(shelf_px, before.total() / 4);
  EXPECT_EQ(near_labelled, 0) << near << " gripper pixels";

  const RunResult bad =
      RunRir({"convert", "--label-rest", "shelf", "--rest-min-depth-m", "-1",
              data_path, dir_ + "/none"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(Contains(bad.err, "--rest-min-depth-m -1")) << bad.err;
  const RunResult both = RunRir({"convert", "--label-rest", "shelf",
                                 "--no-labels", data_path, dir_ + "/none"});
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_TRUE(Contains(both.err, "--no-labels")) << both.err;
}

}  // namespace
}  // namespace rir::cli_test
