// graphs/eval_propagation.yaml end to end on the real APC scene: two views'
// ground truth as the "human" annotation, propagated with the dataset poses
// to the other eight views, scored with the paper's metric. The same graph,
// unchanged, on a simulator rig sequence (sources/Auto detects the format).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"

namespace rir {
namespace {

namespace fs = std::filesystem;

std::string Scene() {
  const char* dir = std::getenv("RIR_DATA_DIR");
  if (dir == nullptr) return "";
  const fs::path p = fs::path(dir) / "apc2016-shelf-scene0000" / "scene-0000";
  return fs::is_directory(p) ? p.string() : "";
}

TEST(EvalPropagationTest, ApcTwoAnnotatedViews) {
  const std::string scene = Scene();
  if (scene.empty()) GTEST_SKIP() << "RIR_DATA_DIR has no APC scene";
  const fs::path out = fs::temp_directory_path() /
                       ("rir_eval_prop_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string graph =
      std::string(RIR_SOURCE_DIR) + "/graphs/eval_propagation.yaml";
  const std::string cmd = std::string(RIR_ANNOT_BINARY) + " run " + graph +
                          " --set input=" + scene +
                          " --set annotated=0,5 --set output=" + out.string() +
                          " > " + out.string() + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;

  // Propagated labels for the eight other views, none for the annotated.
  for (int tick = 0; tick < 10; ++tick) {
    char name[32];
    std::snprintf(name, sizeof(name), "labels/cam0/%06d.png", tick);
    EXPECT_EQ(fs::exists(out / name), tick != 0 && tick != 5) << name;
  }
  StatusOr<cv::Mat> labels =
      ReadLabelImage((out / "labels/cam0/000001.png").string());
  ASSERT_TRUE(labels.ok()) << labels.status();
  EXPECT_GT(cv::countNonZero(*labels), 10000);
  StatusOr<InstanceTable> table =
      ReadInstanceTable((out / "instances.yaml").string());
  ASSERT_TRUE(table.ok()) << table.status();
  // Four objects; association may leave one fragment, never fewer.
  EXPECT_GE(table->instances.size(), 4u);
  EXPECT_LE(table->instances.size(), 5u);
  EXPECT_TRUE(fs::exists(out / "annotations/cam0/000000.json"));
  EXPECT_TRUE(fs::exists(out / "annotations/coco.json"));

  std::ifstream in(out / "label_metrics.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  ASSERT_EQ(report["images"].size(), 8u);
  const nlohmann::json& inst = report["place"]["instance"];
  // Measured 80.6 % / 99.7 % with the defaults (77.3 / 99.8 with the
  // forward-warp transfer, `transfer: splat`); the bars leave room for
  // harmless numeric changes, not for a broken stage.
  EXPECT_GE(inst["precision"].get<double>(), 0.98);
  EXPECT_GE(inst["recall"].get<double>(), 0.65);
  EXPECT_GT(inst["evaluated_px"].get<int64_t>(), 100000);
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

// The demo place's scan at 160x120, every 4th frame: the ground truth of
// four ticks (16 images of the 4-camera rig) is the annotation.
TEST(EvalPropagationTest, SimulatorRigSequence) {
  const fs::path out = fs::temp_directory_path() /
                       ("rir_eval_prop_sim_" + std::to_string(::getpid()));
  fs::remove_all(out);
  fs::create_directories(out);
  const std::string rir = RIR_ANNOT_BINARY;
  const std::string seq = (out / "seq").string();
  const std::string sim = rir +
                          " sim demo --phase train --resolution 160x120 "
                          "--stride 4 --out " +
                          seq + " > " + out.string() + "/sim.log 2>&1";
  ASSERT_EQ(std::system(sim.c_str()), 0) << sim;
  const std::string graph =
      std::string(RIR_SOURCE_DIR) + "/graphs/eval_propagation.yaml";
  const fs::path result = out / "result";
  const std::string cmd =
      rir + " run " + graph + " --set input=" + seq +
      " --set annotated=0,9,18,27 --set output=" + result.string() + " > " +
      out.string() + "/run.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_TRUE(fs::exists(result / "annotations/cam3/000027.json"));
  EXPECT_TRUE(fs::exists(result / "labels/cam2/000001.png"));
  EXPECT_FALSE(fs::exists(result / "labels/cam2/000009.png"))
      << "annotated images are not propagated to";
  std::ifstream in(result / "label_metrics.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  const nlohmann::json& inst = report["place"]["instance"];
  // 36 frames x 4 cameras, less the 16 annotated images.
  EXPECT_EQ(report["images"].size(), 128u);
  // Measured 75.9 % / 99.8 % (four ticks annotated out of 36): the same
  // kind of bars as for APC, far from the measured values.
  EXPECT_GE(inst["precision"].get<double>(), 0.98);
  EXPECT_GE(inst["recall"].get<double>(), 0.6);
  EXPECT_GT(inst["evaluated_px"].get<int64_t>(), 1000000);
  fs::remove_all(out);
}

}  // namespace
}  // namespace rir
