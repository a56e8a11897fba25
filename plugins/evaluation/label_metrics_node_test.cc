// evaluation/LabelMetrics through NodeRunner on the real APC scene: ground
// truth scored against itself (identity and overlap matching), against
// nothing, against relabelled ids, all objects as one id (merge flags), and
// the errors for unknown images.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/labels/annotation_types.h"

namespace rir {
namespace {

namespace fs = std::filesystem;

class LabelMetricsNodeTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load("evaluation", NodeRegistry::Global());
    ASSERT_TRUE(info.ok()) << info.status();
  }
  void SetUp() override {
    const char* dir = std::getenv("RIR_DATA_DIR");
    const fs::path scene =
        fs::path(dir ? dir : "") / "apc2016-shelf-scene0000" / "scene-0000";
    if (dir == nullptr || !fs::is_directory(scene)) {
      GTEST_SKIP() << "RIR_DATA_DIR has no APC scene";
    }
    DatasetOptions options;
    options.last = 2;  // three views are enough
    StatusOr<std::unique_ptr<DatasetReader>> reader =
        OpenDataset(scene.string(), options);
    ASSERT_TRUE(reader.ok()) << reader.status();
    rig_ = (*reader)->rig();
    truth_ = *(*reader)->instances();
    for (int64_t i = 0; i < (*reader)->num_frames(); ++i) {
      StatusOr<RigFrame> f = (*reader)->ReadFrame(i);
      ASSERT_TRUE(f.ok()) << f.status();
      frames_.push_back(*f);
    }
  }
  // Ground truth as a prediction, ids passed through `relabel`.
  LabelMapSet FromTruth(int32_t (*relabel)(int32_t)) const {
    LabelMapSet set;
    set.camera_names = {rig_.cameras[0].name};
    for (const RigFrame& f : frames_) {
      cv::Mat ids = f.labels[0]->ids.clone();
      ids.forEach<int32_t>(
          [relabel](int32_t& v, const int*) { v = relabel(v); });
      set.ids[ImageKey{f.tick, 0}] = ids;
    }
    for (const auto& [id, info] : truth_.instances) {
      InstanceInfo copy = info;
      copy.id = relabel(id);
      set.instances.instances[copy.id] = copy;
    }
    return set;
  }
  StatusOr<nlohmann::json> Run(const LabelMapSet& predicted,
                               const std::string& match) {
    const fs::path report =
        fs::temp_directory_path() /
        ("rir_metrics_" + std::to_string(::getpid()) + ".json");
    NodeRunner runner("type: evaluation/LabelMetrics\nparams: {match: " +
                      match + ", report_path: \"" + report.string() + "\"}");
    if (!runner.status().ok()) return runner.status();
    runner.SetSide("SEQUENCE", InMemorySequencePacket(rig_, frames_).value());
    runner.SetSide("RIG", Packet::Make(rig_));
    runner.SetSide("TRUTH", Packet::Make(truth_));
    runner.SetSide("PREDICTED", Packet::Make(predicted));
    RIR_RETURN_IF_ERROR(runner.Run());
    std::ifstream in(report);
    nlohmann::json j = nlohmann::json::parse(in);
    fs::remove(report);
    return j;
  }

  Rig rig_;
  InstanceTable truth_;
  std::vector<RigFrame> frames_;
};

int32_t Same(int32_t v) { return v; }
int32_t Shifted(int32_t v) { return v == 0 ? 0 : v + 100; }
int32_t Nothing(int32_t) { return 0; }

TEST_F(LabelMetricsNodeTest, TruthAgainstItselfIsPerfect) {
  for (const char* match : {"identity", "overlap"}) {
    StatusOr<nlohmann::json> r = Run(FromTruth(Same), match);
    ASSERT_TRUE(r.ok()) << r.status();
    const nlohmann::json& inst = (*r)["place"]["instance"];
    EXPECT_GT(inst["evaluated_px"].get<int64_t>(), 10000);
    EXPECT_DOUBLE_EQ(inst["recall"].get<double>(), 1.0) << match;
    EXPECT_DOUBLE_EQ(inst["precision"].get<double>(), 1.0) << match;
    EXPECT_EQ((*r)["images"].size(), 3u);
  }
}

TEST_F(LabelMetricsNodeTest, ForeignIdsNeedOverlapMatching) {
  StatusOr<nlohmann::json> identity = Run(FromTruth(Shifted), "identity");
  ASSERT_TRUE(identity.ok()) << identity.status();
  EXPECT_DOUBLE_EQ((*identity)["place"]["instance"]["recall"].get<double>(),
                   0.0);
  // Categories still match: the category level does not depend on ids.
  EXPECT_DOUBLE_EQ((*identity)["place"]["category"]["recall"].get<double>(),
                   1.0);
  StatusOr<nlohmann::json> overlap = Run(FromTruth(Shifted), "overlap");
  ASSERT_TRUE(overlap.ok()) << overlap.status();
  EXPECT_DOUBLE_EQ((*overlap)["place"]["instance"]["recall"].get<double>(),
                   1.0);
}

TEST_F(LabelMetricsNodeTest, NoPredictionHasZeroRecallAndNoPrecision) {
  StatusOr<nlohmann::json> r = Run(FromTruth(Nothing), "identity");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_DOUBLE_EQ((*r)["place"]["instance"]["recall"].get<double>(), 0.0);
  EXPECT_TRUE((*r)["place"]["instance"]["precision"].is_null());
}

// Every object predicted as one id: a merge. It can only be association's
// doing when the objects share a category, so `same_category` follows the
// truth table.
TEST_F(LabelMetricsNodeTest, MergeIsFlaggedWithWhetherCategoriesAgree) {
  LabelMapSet one = FromTruth(Same);
  for (auto& [key, ids] : one.ids) {
    ids.forEach<int32_t>([](int32_t& v, const int*) { v = v == 0 ? 0 : 1; });
  }
  InstanceInfo info = truth_.instances.begin()->second;
  info.id = 1;
  one.instances.instances = {{1, info}};
  StatusOr<nlohmann::json> r = Run(one, "overlap");
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ((*r)["identity"]["merges"].size(), 1u);
  EXPECT_FALSE((*r)["identity"]["merges"][0]["same_category"].get<bool>());
  EXPECT_EQ((*r)["identity"]["merges_same_category"].get<int>(), 0);
  // The same prediction when the two largest objects are both "book".
  const nlohmann::json& merge = (*r)["identity"]["merges"][0];
  truth_.instances.at(merge["truth"].get<int32_t>()).category = "book";
  truth_.instances.at(merge["second_truth"].get<int32_t>()).category = "book";
  r = Run(one, "overlap");
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ((*r)["identity"]["merges"].size(), 1u);
  EXPECT_TRUE((*r)["identity"]["merges"][0]["same_category"].get<bool>());
  EXPECT_EQ((*r)["identity"]["merges_same_category"].get<int>(), 1);
}

TEST_F(LabelMetricsNodeTest, PredictionForAnUnknownImageIsAnError) {
  LabelMapSet set = FromTruth(Same);
  set.ids[ImageKey{42, 0}] = set.ids.begin()->second;
  StatusOr<nlohmann::json> r = Run(set, "identity");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().ToString().find("cam"), std::string::npos);
  EXPECT_NE(r.status().ToString().find("000042 is not among the frames"),
            std::string::npos)
      << r.status();
}

}  // namespace
}  // namespace rir
