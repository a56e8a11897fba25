// The testing phase on real RGB-D data ($RIR_DATA_DIR, i.e.
// ../shared/data/real), through tools/real_data.sh:
//  - APC 2016 shelf: a place from views 0-4, the test on views 5-9 from a
//    start perturbed by 3 cm / 3 deg, 6-DoF motion. Every view is
//    localised within the dataset poses' own accuracy (arm kinematics, off
//    by about 1 cm / 1.5 deg) and labelled with recall above bg+fgwarp's
//    with the dataset's poses and labels (87.6);
//  - 7-Scenes redkitchen: a place from frames 8-37, the test on 38-57 from
//    the same perturbed start: every frame to about a centimetre, and the
//    unlabelled test sequence is reported as not scored.
// The bounds sit under the measured figures (recognition README,
// "Real data") with the margin of the dataset's pose accuracy: a wrong
// motion model, a lost sparse-depth fill or a broken 6-DoF fit misses
// them by far (planar motion flags every APC view, sparse depth without
// the fill halves its recall).

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/test_files.h"

namespace rir::testing {
namespace {

namespace fs = std::filesystem;

std::pair<double, double> InstanceRecallPrecision(const fs::path& summary) {
  const std::string s = FileText(summary);
  double r = -1, p = -1;
  std::sscanf(s.c_str(), "instance recall %lf precision %lf", &r, &p);
  return {r, p};
}

TEST(RealData, ApcAndSevenScenesAreLocalisedAndApcIsLabelled) {
  const char* data = std::getenv("RIR_DATA_DIR");
  if (data == nullptr ||
      !fs::exists(fs::path(data) / "apc2016-shelf-scene0000") ||
      !fs::exists(fs::path(data) / "7scenes-redkitchen-a")) {
    GTEST_SKIP() << "skipped: real data not found (set RIR_DATA_DIR to "
                    "shared/data/real)";
  }
  const fs::path root = fs::temp_directory_path() /
                        ("rir_real_data_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const std::string script =
      std::string(RIR_SOURCE_DIR) + "/tools/real_data.sh";
  const std::string env = std::string("RIR=") + RIR_BINARY + " ";
  ASSERT_EQ(std::system((env + script + " " + root.string() + " > " +
                         (root.string() + ".log") + " 2>&1")
                            .c_str()),
            0)
      << FileText(root.string() + ".log");

  // APC.
  const nlohmann::json apc = nlohmann::json::parse(
      FileText(root / "apc_test_run" / "test_report.json"));
  EXPECT_EQ(apc["frames"].get<int>(), 5);
  EXPECT_EQ(apc["flagged"].get<int>(), 0);
  const nlohmann::json& apc_err = apc["localization_error"];
  EXPECT_LE(apc_err["median_m"].get<double>(), 0.015);
  EXPECT_LE(apc_err["median_deg"].get<double>(), 2.0);
  EXPECT_LE(apc_err["worst_m"].get<double>(), 0.05);
  const auto [recall, precision] =
      InstanceRecallPrecision(root / "apc_test_run" / "summary.txt");
  const auto [warp_recall, warp_precision] = InstanceRecallPrecision(
      root / "apc_baselines" / "bg_fgwarp" / "summary.txt");
  EXPECT_GE(recall, 85.0);
  EXPECT_GE(precision, 93.0);
  EXPECT_GT(warp_recall, 80.0);  // the baseline itself works on this data
  EXPECT_GE(recall, warp_recall);

  // 7-Scenes.
  const nlohmann::json seven = nlohmann::json::parse(
      FileText(root / "7s_test_run" / "test_report.json"));
  EXPECT_EQ(seven["frames"].get<int>(), 20);
  EXPECT_EQ(seven["flagged"].get<int>(), 0);
  const nlohmann::json& seven_err = seven["localization_error"];
  EXPECT_LE(seven_err["median_m"].get<double>(), 0.015);
  EXPECT_LE(seven_err["median_deg"].get<double>(), 0.6);
  EXPECT_LE(seven_err["worst_m"].get<double>(), 0.03);
  const nlohmann::json metrics = nlohmann::json::parse(
      FileText(root / "7s_test_run" / "label_metrics.json"));
  EXPECT_FALSE(metrics["scored"].get<bool>());
  EXPECT_NE(FileText(root / "7s_test_run" / "summary.txt").find("not scored"),
            std::string::npos);

  if (!std::getenv("RIR_KEEP_TEST_DIR")) {
    fs::remove_all(root);
    fs::remove(root.string() + ".log");
  }
}

}  // namespace
}  // namespace rir::testing
