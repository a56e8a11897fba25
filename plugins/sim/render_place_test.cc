// sim/RenderPlace run alone through NodeRunner: the frame count, the ground
// truth on every frame, agreement with the Simulator API, side outputs equal
// to the files `rir sim` writes, and clear errors for bad params.

#include "plugins/sim/render_place.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "engine/runtime/node_runner.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/trajectory_io.h"
#include "engine/vision/io/vision_types_io.h"
#include "plugins/sim/sim_output.h"
#include "plugins/sim/simulator.h"

namespace rir::sim {
namespace {

const NodeRegistry& Registry() {
  static NodeRegistry* registry = [] {
    auto* r = new NodeRegistry;
    const Status types = RegisterVisionTypes(r->types());
    EXPECT_TRUE(types.ok()) << types;
    const Status node = RegisterRenderPlace(*r);
    EXPECT_TRUE(node.ok()) << node;
    return r;
  }();
  return *registry;
}

std::unique_ptr<Simulator> DemoSimulator(const SimOptions& opt) {
  auto path = ResolvePlacePath("demo");
  EXPECT_TRUE(path.ok()) << path.status();
  auto place = LoadPlace(path.value());
  EXPECT_TRUE(place.ok()) << place.status();
  auto sim = Simulator::Create(place.value(), opt);
  EXPECT_TRUE(sim.ok()) << sim.status();
  return std::move(sim).value();
}

const RigFrame& FrameOf(const Packet& p) {
  auto f = p.Get<RigFrame>();
  EXPECT_TRUE(f.ok()) << f.status();
  return *f.value();
}

TEST(RenderPlaceTest, EmitsEveryFrameWithGroundTruth) {
  NodeRunner runner(R"(
    type: sim/RenderPlace
    params: {place: demo, phase: test, stride: 12, resolution: 160x120, seed: 3, threads: 2}
  )",
                    Registry());
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  ASSERT_TRUE(runner.Run().ok());
  SimOptions opt;
  opt.phase = Phase::kTest;
  opt.stride = 12;
  opt.seed = 3;
  opt.rig.width = 160;
  opt.rig.height = 120;
  auto sim = DemoSimulator(opt);
  const std::vector<Packet>& out = runner.Outputs("FRAMES");
  ASSERT_GE(sim->NumFrames(), 3);
  ASSERT_EQ(static_cast<int64_t>(out.size()), sim->NumFrames());
  for (size_t t = 0; t < out.size(); ++t) {
    EXPECT_EQ(out[t].tick(), static_cast<int64_t>(t));
    if (t > 0) EXPECT_GT(out[t].timestamp_s(), out[t - 1].timestamp_s());
    const RigFrame& f = FrameOf(out[t]);
    ASSERT_EQ(f.images.size(), 4u);
    ASSERT_TRUE(f.world_from_base.has_value());
    const Rigid3d expected = sim->WorldFromBase(static_cast<int64_t>(t));
    EXPECT_LT((f.world_from_base->translation - expected.translation).norm(),
              1e-12);
    ASSERT_EQ(f.world_from_camera.size(), 4u);
    ASSERT_EQ(f.labels.size(), 4u);
    int64_t labelled = 0;
    for (size_t c = 0; c < 4; ++c) {
      EXPECT_EQ(f.images[c].color.size(), cv::Size(160, 120));
      EXPECT_EQ(f.images[c].depth.size(), cv::Size(160, 120));
      ASSERT_TRUE(f.world_from_camera[c].has_value()) << c;
      // The camera pose is the frame pose times the TRUE rig's extrinsics.
      const Rigid3d wc = expected * sim->true_rig().cameras[c].base_from_camera;
      EXPECT_LT((f.world_from_camera[c]->translation - wc.translation).norm(),
                1e-12);
      ASSERT_TRUE(f.labels[c].has_value()) << c;
      labelled += cv::countNonZero(f.labels[c]->ids);
    }
    EXPECT_GT(labelled, 4 * 160 * 120 / 2)
        << "frame " << t;  // a room: mostly surfaces
  }
  // The node renders exactly what the Simulator renders (same seed, noise).
  auto direct = sim->RenderFrame(1);
  ASSERT_TRUE(direct.ok());
  const RigFrame& f1 = FrameOf(out[1]);
  for (size_t c = 0; c < 4; ++c) {
    EXPECT_EQ(
        cv::norm(direct->images[c].depth, f1.images[c].depth, cv::NORM_INF), 0)
        << c;
    EXPECT_EQ(
        cv::norm(direct->images[c].color, f1.images[c].color, cv::NORM_INF), 0)
        << c;
  }
}

TEST(RenderPlaceTest, MaxFramesAndNoiseOff) {
  NodeRunner runner(R"(
    type: sim/RenderPlace
    params: {place: demo, resolution: 160x120, max_frames: 3, noise: false}
  )",
                    Registry());
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  ASSERT_TRUE(runner.Run().ok());
  ASSERT_EQ(runner.Outputs("FRAMES").size(), 3u);
  // Noise off: every labelled pixel has exact, valid depth (no dropouts).
  const RigFrame& f = FrameOf(runner.Outputs("FRAMES")[0]);
  for (size_t c = 0; c < 4; ++c) {
    const cv::Mat valid = f.images[c].depth > 0,
                  labelled = f.labels[c]->ids != 0;
    EXPECT_EQ(cv::countNonZero(valid != labelled), 0) << c;
  }
}

template <typename T>
const T& SideOf(const NodeRunner& runner, const std::string& port) {
  static const T kEmpty{};
  const std::vector<Packet>& out = runner.Outputs(port);
  EXPECT_EQ(out.size(), 1u) << port << " must be set exactly once";
  if (out.size() != 1) return kEmpty;
  auto value = out[0].Get<T>();
  EXPECT_TRUE(value.ok()) << port << ": " << value.status();
  return value.ok() ? *value.value() : kEmpty;
}

std::string FileText(const std::string& path) {
  auto text = ReadTextFile(path);
  EXPECT_TRUE(text.ok()) << text.status();
  return text.ok() ? *text : "";
}

// RIG, TRUE_RIG and TRUTH are what `rir sim` writes into rig.yaml,
// rig_groundtruth.yaml and groundtruth.txt for the same place, seed and
// stride (compared as the files' exact text), and TRUTH has one entry per
// emitted frame with that frame's stamp and pose; max_frames cuts it.
TEST(RenderPlaceTest, SideOutputsEqualWhatRirSimWrites) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() /
                       ("rir_render_place_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  SimOptions opt;
  opt.stride = 6;
  opt.seed = 4;
  opt.rig.width = 160;
  opt.rig.height = 120;
  auto sim = DemoSimulator(opt);
  ASSERT_TRUE(WriteSimulation(*sim, dir.string(), {}).ok());

  NodeRunner runner(R"(
    type: sim/RenderPlace
    params: {place: demo, phase: train, stride: 6, seed: 4, resolution: 160x120}
  )",
                    Registry());
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  ASSERT_TRUE(runner.Run().ok());
  const Rig& rig = SideOf<Rig>(runner, "RIG");
  const Rig& true_rig = SideOf<Rig>(runner, "TRUE_RIG");
  const Trajectory& truth = SideOf<Trajectory>(runner, "TRUTH");
  EXPECT_EQ(FormatRigYaml(rig), FileText((dir / "rig.yaml").string()));
  EXPECT_EQ(FormatRigYaml(true_rig),
            FileText((dir / "rig_groundtruth.yaml").string()));
  EXPECT_NE(FormatRigYaml(rig), FormatRigYaml(true_rig));
  EXPECT_EQ(FormatTumTrajectory(truth, "world_from_base, one pose per tick"),
            FileText((dir / "groundtruth.txt").string()));

  const std::vector<Packet>& frames = runner.Outputs("FRAMES");
  ASSERT_GE(frames.size(), 10u);
  ASSERT_EQ(truth.entries.size(), frames.size());
  for (size_t t = 0; t < frames.size(); ++t) {
    const RigFrame& f = FrameOf(frames[t]);
    EXPECT_EQ(truth.entries[t].timestamp_s, frames[t].timestamp_s()) << t;
    EXPECT_EQ(truth.entries[t].timestamp_s, f.timestamp_s) << t;
    EXPECT_EQ(
        (truth.entries[t].pose.translation - f.world_from_base->translation)
            .norm(),
        0)
        << t;
    // The images come from the true rig: camera poses agree with TRUE_RIG.
    const Rigid3d wc =
        truth.entries[t].pose * true_rig.cameras[2].base_from_camera;
    EXPECT_LT((wc.translation - f.world_from_camera[2]->translation).norm(),
              1e-12)
        << t;
  }

  NodeRunner cut(R"(
    type: sim/RenderPlace
    params: {place: demo, stride: 6, seed: 4, resolution: 160x120, max_frames: 4}
  )",
                 Registry());
  ASSERT_TRUE(cut.status().ok()) << cut.status();
  ASSERT_TRUE(cut.Run().ok());
  const Trajectory& prefix = SideOf<Trajectory>(cut, "TRUTH");
  ASSERT_EQ(prefix.entries.size(), 4u);
  EXPECT_EQ(cut.Outputs("FRAMES").size(), 4u);
  for (size_t t = 0; t < 4; ++t) {
    EXPECT_EQ(prefix.entries[t].timestamp_s, truth.entries[t].timestamp_s);
  }
  fs::remove_all(dir);
}

// Runs `params` and returns the error (construction or Open).
std::string ErrorOf(const std::string& params) {
  NodeRunner runner("type: sim/RenderPlace\nparams: " + params + "\n",
                    Registry());
  if (!runner.status().ok()) return runner.status().ToString();
  const Status s = runner.Run();
  return s.ok() ? "" : s.ToString();
}

TEST(RenderPlaceTest, BadParamsGiveClearErrors) {
  struct Case {
    const char* params;
    std::vector<const char*> words;  // all must appear in the message
  };
  const Case cases[] = {
      {"{place: demo, stride: 0}", {"stride", "1"}},
      {"{place: demo, threads: 0}", {"threads"}},
      {"{place: demo, seed: -1}", {"seed"}},
      {"{place: demo, phase: sideways}", {"phase", "sideways"}},
      {"{place: demo, resolution: big}", {"resolution", "big"}},
      {"{place: demo, resolution: 0x480}", {"resolution"}},
      {"{place: no_such_place}", {"no_such_place"}},
      {"{place: demo, strid: 2}", {"strid"}},
  };
  for (const Case& c : cases) {
    const std::string error = ErrorOf(c.params);
    ASSERT_FALSE(error.empty()) << c.params << " was accepted";
    for (const char* w : c.words) {
      EXPECT_NE(error.find(w), std::string::npos) << c.params << ": " << error;
    }
  }
}

}  // namespace
}  // namespace rir::sim
