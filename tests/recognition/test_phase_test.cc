// graphs/test.yaml on the demo place trained by graphs/train.yaml (SfM
// poses, simulated annotation), 320x240, every 3rd training frame and
// every 2nd test frame of the evening revisit:
//  - from the ground-truth first pose every frame is localised to the
//    centimetre and labelled with high recall and precision;
//  - a first pose perturbed by 5 cm / 3 deg is corrected to the same pose;
//  - without a first pose, relocalisation finds it;
//  - frames of another place (the kitchen) are flagged, not accepted;
//  - a place of another format version, a place without its background
//    model for the render's votes, a sequence of another rig, a truth start
//    without ground truth and a planar given start for a 6-DoF run are
//    errors naming what is wrong;
//  - a new object makes annotation requests; once a simulated human's
//    answer is folded into the place (rir place fold), later frames label
//    it with its new instance and ask about it less.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "engine/vision/io/annotation_bundle.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/labelme.h"
#include "tests/recognition/answer_requests.h"
#include "tests/test_files.h"

namespace rir::testing {
namespace {

namespace fs = std::filesystem;

int Rir(const std::string& args, const fs::path& log) {
  return RunLogged(RIR_BINARY, args, log);
}

std::vector<nlohmann::json> Frames(const fs::path& out) {
  std::vector<nlohmann::json> frames;
  std::ifstream in(out / "frames.jsonl");
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) frames.push_back(nlohmann::json::parse(line));
  }
  return frames;
}

// "instance recall R precision P, ..." of summary.txt.
std::pair<double, double> InstanceRecallPrecision(const fs::path& out) {
  const std::string s = FileText(out / "summary.txt");
  double r = -1, p = -1;
  std::sscanf(s.c_str(), "instance recall %lf precision %lf", &r, &p);
  return {r, p};
}

class TestPhaseTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() /
            ("rir_test_phase_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    const std::string res = " --resolution 320x240 --overwrite";
    ASSERT_EQ(Rir("sim demo --phase train --stride 3 --out " +
                      (root_ / "train").string() + res,
                  root_ / "sim_train.log"),
              0);
    ASSERT_EQ(Rir("sim demo --phase test --stride 2 --out " +
                      (root_ / "test").string() + res,
                  root_ / "sim_test.log"),
              0);
    ASSERT_EQ(Rir("sim kitchen --phase test --stride 40 --out " +
                      (root_ / "other").string() + res,
                  root_ / "sim_other.log"),
              0);
    ASSERT_EQ(
        Rir("run " + std::string(RIR_SOURCE_DIR) +
                "/graphs/train.yaml --set input=" + (root_ / "train").string() +
                " --set output=" + (root_ / "place").string(),
            root_ / "train.log"),
        0)
        << FileText(root_ / "train.log");
  }
  static void TearDownTestSuite() {
    if (!std::getenv("RIR_KEEP_TEST_DIR")) fs::remove_all(root_);
  }

  // graphs/test.yaml into root_/name; the exit status.
  static int Test(const std::string& name, const std::string& input,
                  const std::string& extra = "",
                  const std::string& place = "place") {
    return Rir("run " + std::string(RIR_SOURCE_DIR) +
                   "/graphs/test.yaml --set place=" + (root_ / place).string() +
                   " --set input=" + (root_ / input).string() +
                   " --set output=" + (root_ / name).string() + " " + extra,
               root_ / (name + ".log"));
  }
  // The truth-start run, made once for the tests that read it.
  static int TruthRun() {
    static const int status = Test("truth", "test");
    return status;
  }
  static std::string Log(const std::string& name) {
    return FileText(root_ / (name + ".log"));
  }

  static fs::path root_;
};
fs::path TestPhaseTest::root_;

TEST_F(TestPhaseTest, TruthStartLocalisesAndLabelsEveryFrame) {
  ASSERT_EQ(TruthRun(), 0) << Log("truth");
  const nlohmann::json report =
      nlohmann::json::parse(FileText(root_ / "truth" / "test_report.json"));
  EXPECT_EQ(report["flagged"].get<int>(), 0);
  const nlohmann::json& err = report["localization_error"];
  EXPECT_EQ(err["frames"].get<int>(), report["frames"].get<int>());
  EXPECT_LE(err["median_m"].get<double>(), 0.01);
  EXPECT_LE(err["median_deg"].get<double>(), 0.5);
  EXPECT_LE(err["worst_m"].get<double>(), 0.05);
  EXPECT_EQ(err["unflagged_beyond_5cm"].get<int>(), 0);
  const auto [recall, precision] = InstanceRecallPrecision(root_ / "truth");
  EXPECT_GE(recall, 88.0);
  EXPECT_GE(precision, 99.0);
  // Every test image has a label map, and the trajectory every frame.
  int maps = 0;
  for (const auto& f :
       fs::recursive_directory_iterator(root_ / "truth" / "labels")) {
    maps += f.is_regular_file();
  }
  EXPECT_EQ(maps, 4 * report["frames"].get<int>());
}

TEST_F(TestPhaseTest, PerturbedStartIsCorrectedToTheSamePose) {
  ASSERT_EQ(TruthRun(), 0) << Log("truth");
  ASSERT_EQ(Test("perturbed", "test",
                 "--set localize.perturb_m=0.05 --set localize.perturb_deg=3"),
            0)
      << Log("perturbed");
  const nlohmann::json a = Frames(root_ / "truth").at(0);
  const nlohmann::json b = Frames(root_ / "perturbed").at(0);
  EXPECT_FALSE(b["flagged"].get<bool>());
  // It was moved back: by about the perturbation (the truth start is a
  // few millimetres off the refined pose itself).
  EXPECT_GT(b["correction_m"].get<double>(), 0.03);
  EXPECT_GT(b["correction_deg"].get<double>(), 2.5);
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double d = a["world_from_base"]["t"][i].get<double>() -
                     b["world_from_base"]["t"][i].get<double>();
    d2 += d * d;
  }
  EXPECT_LE(std::sqrt(d2), 0.005);
  EXPECT_LE(b["error_m"].get<double>(), 0.01);
  EXPECT_LE(b["error_deg"].get<double>(), 0.5);
}

TEST_F(TestPhaseTest, RelocalisationFindsTheFirstPoseWithoutAPrior) {
  ASSERT_EQ(Test("reloc", "test", "--set initial_pose=relocalize"), 0)
      << Log("reloc");
  const nlohmann::json first = Frames(root_ / "reloc").at(0);
  EXPECT_FALSE(first["flagged"].get<bool>()) << first.dump();
  EXPECT_TRUE(first["relocalized"].get<bool>());
  EXPECT_LE(first["error_m"].get<double>(), 0.02);
}

TEST_F(TestPhaseTest, FramesOfAnotherPlaceAreFlagged) {
  ASSERT_EQ(Test("other_run", "other", "--set initial_pose=relocalize"), 0)
      << Log("other_run");
  const std::vector<nlohmann::json> frames = Frames(root_ / "other_run");
  ASSERT_GE(frames.size(), 5u);
  for (const nlohmann::json& f : frames) {
    EXPECT_TRUE(f["flagged"].get<bool>()) << f.dump();
    EXPECT_FALSE(f["failure"].get<std::string>().empty());
  }
}

TEST_F(TestPhaseTest, BadInputsAreNamed) {
  // A place of another format version.
  fs::copy(root_ / "place", root_ / "place_v99", fs::copy_options::recursive);
  std::string manifest = FileText(root_ / "place_v99" / "place.yaml");
  const size_t at = manifest.find("format_version: 2");
  ASSERT_NE(at, std::string::npos);
  manifest.replace(at, 17, "format_version: 99");
  std::ofstream(root_ / "place_v99" / "place.yaml") << manifest;
  EXPECT_NE(Test("bad_version", "test", "", "place_v99"), 0);
  EXPECT_NE(Log("bad_version").find("place.yaml"), std::string::npos)
      << Log("bad_version");
  // A place whose background model is gone, for the render's votes.
  fs::copy(root_ / "place", root_ / "place_no_bg", fs::copy_options::recursive);
  fs::remove(root_ / "place_no_bg" / "background.bt");
  EXPECT_NE(Test("bad_background", "test", "--set label.background=render",
                 "place_no_bg"),
            0);
  EXPECT_NE(Log("bad_background").find("param background"), std::string::npos)
      << Log("bad_background");
  EXPECT_NE(Log("bad_background").find("background.bt"), std::string::npos)
      << Log("bad_background");
  // A sequence of another rig (another image size).
  ASSERT_EQ(Rir("sim demo --phase test --stride 20 --resolution 160x120 "
                "--overwrite --out " +
                    (root_ / "small").string(),
                root_ / "sim_small.log"),
            0);
  EXPECT_NE(Test("bad_rig", "small"), 0);
  EXPECT_NE(Log("bad_rig").find("input RIG"), std::string::npos)
      << Log("bad_rig");
  // A truth start on a sequence without ground-truth poses.
  fs::copy(root_ / "test", root_ / "no_truth", fs::copy_options::recursive);
  fs::remove(root_ / "no_truth" / "groundtruth.txt");
  EXPECT_NE(Test("bad_truth", "no_truth"), 0);
  EXPECT_NE(Log("bad_truth").find("initial_pose"), std::string::npos)
      << Log("bad_truth");
  // A given (planar) first pose for a 6-DoF run.
  EXPECT_NE(Test("bad_given", "test",
                 "--set initial_pose=given --set localize.motion=rigid"),
            0);
  EXPECT_NE(Log("bad_given").find("param initial_pose: given"),
            std::string::npos)
      << Log("bad_given");
}

// The simulated human: every requested view of `run` answered from the
// test sequence's ground truth, for the new instances. Returns the
// ground-truth ids answered.
std::set<int32_t> AnswerRequests(const fs::path& run,
                                 const fs::path& sequence) {
  return AnswerRequestsFromTruth(
      run, sequence, [](const InstanceInfo& i) { return i.status == "new"; });
}

// Share of the pixels of ground-truth instances `ids` that `run` labels
// with an instance that is not in `place_table`.
double NewObjectsLabelledNew(const fs::path& run, const fs::path& sequence,
                             const fs::path& place_table,
                             const std::set<int32_t>& ids) {
  StatusOr<InstanceTable> truth =
      ReadInstanceTable((sequence / "instances.yaml").string());
  StatusOr<InstanceTable> before = ReadInstanceTable(place_table.string());
  if (!truth.ok() || !before.ok()) return -1;
  int64_t total = 0, hit = 0;
  for (const nlohmann::json& frame : Frames(run)) {
    for (const auto& cam : fs::directory_iterator(run / "labels")) {
      char run_name[32], seq_name[32];
      std::snprintf(run_name, sizeof(run_name), "%06lld.png",
                    static_cast<long long>(frame["tick"].get<int64_t>()));
      std::snprintf(
          seq_name, sizeof(seq_name), "%06lld.png",
          static_cast<long long>(frame["sequence_index"].get<int64_t>()));
      const std::string camera = cam.path().filename().string();
      StatusOr<cv::Mat> gt =
          ReadLabelImage((sequence / "labels" / camera / seq_name).string());
      StatusOr<cv::Mat> got = ReadLabelImage((cam.path() / run_name).string());
      if (!gt.ok() || !got.ok()) return -1;
      for (int v = 0; v < gt->rows; ++v) {
        for (int u = 0; u < gt->cols; ++u) {
          if (ids.count(gt->at<int32_t>(v, u)) == 0) continue;
          ++total;
          const int32_t id = got->at<int32_t>(v, u);
          hit += id != 0 && before->Find(id) == nullptr;
        }
      }
    }
  }
  return total == 0 ? -1 : static_cast<double>(hit) / total;
}

int Requests(const fs::path& run) {
  return nlohmann::json::parse(
             FileText(run / "test_report.json"))["requests"]["regions"]
      .get<int>();
}

TEST_F(TestPhaseTest, ANewObjectIsAskedAboutThenRecognisedAfterTheAnswer) {
  // The evening revisit's new box and can stand in view of camera 3 in the
  // second half of the path: frames 0-13 ask about them, 14-19 come later.
  fs::copy(root_ / "place", root_ / "place_fold", fs::copy_options::recursive);
  ASSERT_EQ(Test("ask", "test", "--set frames.last=13", "place_fold"), 0)
      << Log("ask");
  EXPECT_GE(Requests(root_ / "ask"), 1);
  ASSERT_TRUE(fs::exists(root_ / "ask" / "requests" / "tasks.json"));
  // The requests are a bundle `rir annotate serve` opens: pre-filled
  // outlines, labelled "unknown" until answered.
  StatusOr<AnnotationBundle> bundle =
      ReadAnnotationBundle((root_ / "ask" / "requests").string());
  ASSERT_TRUE(bundle.ok()) << bundle.status();
  ASSERT_FALSE(bundle->tasks.empty());
  StatusOr<LabelMeDocument> first = ReadLabelMe(
      (fs::path(bundle->dir) / bundle->tasks[0].annotation).string());
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_FALSE(first->shapes.empty());
  EXPECT_EQ(first->shapes[0].label, kUnansweredLabel);

  // Before any answer, a fold changes nothing.
  ASSERT_EQ(Rir("place fold " + (root_ / "place_fold").string() + " --run " +
                    (root_ / "ask").string(),
                root_ / "fold0.log"),
            0)
      << FileText(root_ / "fold0.log");
  EXPECT_NE(FileText(root_ / "fold0.log").find("0 new instances"),
            std::string::npos)
      << FileText(root_ / "fold0.log");

  const std::set<int32_t> answered =
      AnswerRequests(root_ / "ask", root_ / "test");
  ASSERT_FALSE(answered.empty());
  ASSERT_EQ(Rir("place fold " + (root_ / "place_fold").string() + " --run " +
                    (root_ / "ask").string(),
                root_ / "fold.log"),
            0)
      << FileText(root_ / "fold.log");
  const std::string fold_log = FileText(root_ / "fold.log");
  EXPECT_EQ(fold_log.find(" 0 new instances"), std::string::npos) << fold_log;

  // The later frames, against the place before and after the fold.
  ASSERT_EQ(Test("later_before", "test", "--set frames.first=14"), 0)
      << Log("later_before");
  ASSERT_EQ(Test("later_after", "test", "--set frames.first=14", "place_fold"),
            0)
      << Log("later_after");
  const fs::path table = root_ / "place" / "instances.yaml";
  EXPECT_EQ(NewObjectsLabelledNew(root_ / "later_before", root_ / "test", table,
                                  answered),
            0.0);
  const double after = NewObjectsLabelledNew(root_ / "later_after",
                                             root_ / "test", table, answered);
  std::printf(
      "answered new objects' pixels labelled new in later frames: %.3f\n",
      after);
  // At 320x240 the box gets no SIFT model (too few keypoints per view), so
  // the later frames label it by the answered keyframes' warp alone: the
  // faces those frames saw (about a quarter of its pixels from the later
  // viewpoints), never its faces first seen later.
  EXPECT_GE(after, 0.2);
  // The answered views' own labels are the answer now.
  EXPECT_GT(
      NewObjectsLabelledNew(root_ / "ask", root_ / "test", table, answered),
      0.0);
  EXPECT_LT(Requests(root_ / "later_after"), Requests(root_ / "later_before"));
}

}  // namespace
}  // namespace rir::testing
