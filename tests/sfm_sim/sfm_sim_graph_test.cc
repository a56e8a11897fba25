// graphs/train_sfm_sim.yaml end to end: `rir run` renders the demo place on
// the fly (320x240, the first kFrames rig frames), runs the panoramic SfM
// and writes the result and the truth folder; `rir_eval_sfm` scores the run
// from that truth folder alone. The bounds are loose (a regression fails,
// the benchmark holds the tight goals); measured values are in the comments.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/trajectory_io.h"
#include "tests/cli/cli_runner.h"

namespace rir {
namespace {

namespace fs = std::filesystem;
using cli_test::RunProgram;
using cli_test::RunRir;

constexpr int kFrames = 48;

class SfmSimGraphTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = new std::string(cli_test::MakeTempDir("rir_sfm_sim"));
    run_ = new cli_test::RunResult(RunRir(
        {"run", std::string(RIR_GRAPH_DIR) + "/train_sfm_sim.yaml", "--threads",
         "2", "--set", "place=demo", "--set", "resolution=320x240", "--set",
         "max_frames=" + std::to_string(kFrames), "--set", "output=" + *out_}));
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*out_, ec);
    delete out_;
    delete run_;
  }
  static std::string* out_;
  static cli_test::RunResult* run_;
};
std::string* SfmSimGraphTest::out_ = nullptr;
cli_test::RunResult* SfmSimGraphTest::run_ = nullptr;

TEST_F(SfmSimGraphTest, RunWritesResultAndTruth) {
  ASSERT_EQ(run_->exit_code, 0) << run_->command << "\n"
                                << run_->out << run_->err;
  const std::string out = *out_;
  for (const char* f :
       {"trajectory.txt", "rig.yaml", "cloud.ply", "report.json",
        "run_report.json", "truth/rig.yaml", "truth/rig_groundtruth.yaml",
        "truth/groundtruth.txt", "truth/frames.txt"}) {
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  }
  // The truth folder is a rig sequence without images: one pose per
  // rendered frame, and the nominal rig differs from the true one.
  EXPECT_FALSE(fs::exists(out + "/truth/cam0"));
  auto truth = OpenDataset(out + "/truth", {});
  ASSERT_TRUE(truth.ok()) << truth.status();
  EXPECT_EQ((*truth)->num_frames(), kFrames);
  EXPECT_TRUE((*truth)->ground_truth().true_rig);
  EXPECT_NE(FormatRigYaml((*truth)->rig()),
            FormatRigYaml((*truth)->true_rig()));
  // The run report counts what flowed: kFrames frames rendered and lifted.
  const auto report =
      nlohmann::json::parse(cli_test::ReadFileOrEmpty(out + "/run_report.json"),
                            nullptr, /*allow_exceptions=*/false);
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report.value("ticks", -1), kFrames);
  auto trajectory = ReadTumTrajectory(out + "/trajectory.txt");
  ASSERT_TRUE(trajectory.ok()) << trajectory.status();
  // Stamps are the truth's: every estimated pose has a true one.
  for (const auto& e : trajectory->entries) {
    bool found = false;
    for (int64_t i = 0; i < (*truth)->num_frames() && !found; ++i) {
      found = std::abs((*truth)->timestamp_s(i) - e.timestamp_s) < 1e-6;
    }
    EXPECT_TRUE(found) << "estimated stamp " << e.timestamp_s;
  }
}

TEST_F(SfmSimGraphTest, EvalFromTheTruthFolderGivesAnAccurateTrajectory) {
  ASSERT_EQ(run_->exit_code, 0) << run_->out << run_->err;
  const cli_test::RunResult eval =
      RunProgram(RIR_EVAL_SFM_BINARY, {"--pairs", *out_ + "/truth", *out_});
  ASSERT_EQ(eval.exit_code, 0) << eval.command << "\n" << eval.err;
  const auto j = nlohmann::json::parse(eval.out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << eval.out;
  EXPECT_EQ(j.value("frames", -1), kFrames);
  // Measured (deterministic): 43 of 48 frames
  // placed, base ATE 0.37 cm, camera-0 ATE 0.35 cm, 0 false pairs kept of
  // 139 aligned, mean rotation error of cam1..3 relative to cam0 1.04 deg
  // calibrated against 2.98 deg nominal.
  EXPECT_GE(j.value("placed_frames", 0), 40) << eval.out;
  EXPECT_LT(j.value("ate_camera0_rmse_m", 1.0), 0.01) << eval.out;
  EXPECT_LT(j.value("ate_rmse_m", 1.0), 0.015) << eval.out;
  ASSERT_TRUE(j.contains("pairs")) << eval.out;
  EXPECT_LE(j["pairs"].value("false_kept", 99), 2) << eval.out;
  // The rig calibration helps: the calibrated extrinsics are much closer to
  // the true ones than the nominal rig the SfM started from.
  ASSERT_TRUE(j.contains("extrinsics_calibrated")) << eval.out;
  double calibrated_deg = 0, nominal_deg = 0;
  for (size_t c = 1; c < 4; ++c) {
    calibrated_deg += j["extrinsics_calibrated"][c].value(
        "relative_to_cam0_rotation_deg", 99.0);
    nominal_deg +=
        j["extrinsics_nominal"][c].value("relative_to_cam0_rotation_deg", 0.0);
  }
  EXPECT_LT(calibrated_deg, 0.7 * nominal_deg) << eval.out;
}

// The first stop of a training scan: every base position is the same point,
// so the base ATE alignment is undetermined; rir_eval_sfm says so and still
// reports the camera-0 ATE (camera 0 circles the stop).
TEST(SfmSimGraphOneStopTest,
     EvalReportsCameraZeroAteWhenTheBaseOneIsUndetermined) {
  const std::string out = cli_test::MakeTempDir("rir_sfm_sim_stop");
  const cli_test::RunResult run = RunRir(
      {"run", std::string(RIR_GRAPH_DIR) + "/train_sfm_sim.yaml", "--threads",
       "2", "--set", "place=demo", "--set", "resolution=320x240", "--set",
       "max_frames=12", "--set", "output=" + out});
  ASSERT_EQ(run.exit_code, 0) << run.command << "\n" << run.out << run.err;
  const cli_test::RunResult eval =
      RunProgram(RIR_EVAL_SFM_BINARY, {out + "/truth", out});
  ASSERT_EQ(eval.exit_code, 0) << eval.command << "\n" << eval.err;
  const auto j = nlohmann::json::parse(eval.out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << eval.out;
  EXPECT_FALSE(j.contains("ate_rmse_m")) << eval.out;
  EXPECT_NE(j.value("ate_error", "").find("undetermined"), std::string::npos)
      << eval.out;
  // Measured: 12 of 12 placed, camera-0 ATE 1.28 cm (rotation in place only).
  EXPECT_EQ(j.value("placed_frames", 0), 12) << eval.out;
  EXPECT_LT(j.value("ate_camera0_rmse_m", 1.0), 0.04) << eval.out;
  std::error_code ec;
  fs::remove_all(out, ec);
}

}  // namespace
}  // namespace rir
