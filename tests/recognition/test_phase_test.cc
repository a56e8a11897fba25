// graphs/test.yaml on the demo place trained by graphs/train.yaml (SfM
// poses, simulated annotation), 320x240, every 3rd training frame and
// every 2nd test frame of the evening revisit:
//  - from the ground-truth first pose every frame is localised to the
//    centimetre and labelled with high recall and precision;
//  - a first pose perturbed by 5 cm / 3 deg is corrected to the same pose;
//  - without a first pose, relocalisation finds it;
//  - frames of another place (the kitchen) are flagged, not accepted;
//  - a place of another format version, a sequence of another rig and a
//    truth start without ground truth are errors naming what is wrong.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace rir::testing {
namespace {

namespace fs = std::filesystem;

std::string FileText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

int Rir(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(RIR_BINARY) + " " + args + " > " +
                          log.string() + " 2>&1";
  return std::system(cmd.c_str());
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
    ASSERT_EQ(Rir("run " + std::string(RIR_SOURCE_DIR) +
                      "/graphs/train.yaml --set input=" +
                      (root_ / "train").string() +
                      " --set output=" + (root_ / "place").string(),
                  root_ / "train.log"),
              0)
        << FileText(root_ / "train.log");
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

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
  for (const auto& f : fs::recursive_directory_iterator(root_ / "truth" / "labels")) {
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
  // A sequence of another rig (another image size).
  ASSERT_EQ(Rir("sim demo --phase test --stride 20 --resolution 160x120 "
                "--overwrite --out " + (root_ / "small").string(),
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
}

}  // namespace
}  // namespace rir::testing
