// sim/WriteGroundTruth through NodeRunner: the truth folder it writes is
// byte-identical to the index files of `rir sim` for the same simulation,
// opens as a rig sequence without images (what rir_eval_sfm reads), and bad
// inputs give clear errors.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "engine/runtime/node_runner.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/trajectory_io.h"
#include "engine/vision/io/vision_types_io.h"
#include "plugins/sim/render_place.h"
#include "plugins/sim/sim_output.h"
#include "plugins/sim/simulator.h"

namespace rir::sim {
namespace {

namespace fs = std::filesystem;

const NodeRegistry& Registry() {
  static NodeRegistry* registry = [] {
    auto* r = new NodeRegistry;
    const Status types = RegisterVisionTypes(r->types());
    EXPECT_TRUE(types.ok()) << types;
    const Status node = RegisterWriteGroundTruth(*r);
    EXPECT_TRUE(node.ok()) << node;
    return r;
  }();
  return *registry;
}

fs::path TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() /
      ("rir_write_gt_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

std::string FileText(const fs::path& path) {
  auto text = ReadTextFile(path.string());
  EXPECT_TRUE(text.ok()) << text.status();
  return text.ok() ? *text : "";
}

std::unique_ptr<Simulator> Demo(const SimOptions& opt) {
  auto path = ResolvePlacePath("demo");
  EXPECT_TRUE(path.ok()) << path.status();
  auto place = LoadPlace(path.value());
  EXPECT_TRUE(place.ok()) << place.status();
  auto sim = Simulator::Create(place.value(), opt);
  EXPECT_TRUE(sim.ok()) << sim.status();
  return std::move(sim).value();
}

Trajectory TruthOf(const Simulator& sim) {
  Trajectory truth;
  for (int64_t t = 0; t < sim.NumFrames(); ++t) {
    truth.entries.push_back({sim.Timestamp(t), sim.WorldFromBase(t)});
  }
  return truth;
}

// Runs the writer into `dir` with the given side values (TRUE_RIG optional).
Status Write(const fs::path& dir, const Rig& rig, const Rig* true_rig,
             const Trajectory& truth) {
  NodeRunner runner(
      "type: sim/WriteGroundTruth\nparams: {dir: \"" + dir.string() + "\"}\n",
      Registry());
  if (!runner.status().ok()) return runner.status();
  runner.SetSide("RIG", Packet::Make<Rig>(rig));
  if (true_rig != nullptr)
    runner.SetSide("TRUE_RIG", Packet::Make<Rig>(*true_rig));
  runner.SetSide("TRUTH", Packet::Make<Trajectory>(truth));
  return runner.Run();
}

TEST(WriteGroundTruthTest, SameFilesAsRirSimAndOpensAsASequence) {
  SimOptions opt;
  opt.stride = 7;
  opt.seed = 9;
  opt.rig.width = 160;
  opt.rig.height = 120;
  auto sim = Demo(opt);
  const fs::path seq = TempDir("seq"), truth_dir = TempDir("truth");
  ASSERT_TRUE(WriteSimulation(*sim, seq.string(), {}).ok());
  const Trajectory truth = TruthOf(*sim);
  ASSERT_TRUE(
      Write(truth_dir / "nested", sim->nominal_rig(), &sim->true_rig(), truth)
          .ok());
  for (const char* f :
       {"rig.yaml", "rig_groundtruth.yaml", "groundtruth.txt", "frames.txt"}) {
    EXPECT_EQ(FileText(truth_dir / "nested" / f), FileText(seq / f)) << f;
  }
  // What rir_eval_sfm reads: the nominal and true rig and every pose by
  // frame, without images.
  auto reader = OpenDataset((truth_dir / "nested").string(), {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->format(), "rig_sequence");
  ASSERT_EQ((*reader)->num_frames(), sim->NumFrames());
  EXPECT_TRUE((*reader)->ground_truth().poses);
  EXPECT_TRUE((*reader)->ground_truth().true_rig);
  for (int64_t i = 0; i < (*reader)->num_frames(); ++i) {
    const std::optional<Rigid3d> pose = (*reader)->world_from_base(i);
    ASSERT_TRUE(pose.has_value()) << i;
    // groundtruth.txt keeps 9 digits: the read pose is within 1e-8 m.
    EXPECT_LT((pose->translation - sim->WorldFromBase(i).translation).norm(),
              1e-8)
        << i;
  }
  EXPECT_NEAR((*reader)->true_rig().cameras[1].base_from_camera.translation.x(),
              sim->true_rig().cameras[1].base_from_camera.translation.x(),
              1e-12);
  // Rewriting without TRUE_RIG removes the stale rig_groundtruth.yaml.
  ASSERT_TRUE(
      Write(truth_dir / "nested", sim->nominal_rig(), nullptr, truth).ok());
  EXPECT_FALSE(fs::exists(truth_dir / "nested" / "rig_groundtruth.yaml"));
  fs::remove_all(seq);
  fs::remove_all(truth_dir);
}

TEST(WriteGroundTruthTest, BadInputsGiveClearErrors) {
  SimOptions opt;
  opt.stride = 20;
  opt.rig.width = 160;
  opt.rig.height = 120;
  auto sim = Demo(opt);
  const Trajectory truth = TruthOf(*sim);
  const fs::path dir = TempDir("bad");

  // A real rig sequence (images in cam0/color) is refused, untouched.
  fs::create_directories(dir / "cam0" / "color");
  Status s = Write(dir, sim->nominal_rig(), &sim->true_rig(), truth);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.ToString().find("cam0/color"), std::string::npos) << s;
  EXPECT_FALSE(fs::exists(dir / "frames.txt"));
  fs::remove_all(dir);

  Rig three = sim->true_rig();
  three.cameras.pop_back();
  s = Write(dir, sim->nominal_rig(), &three, truth);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.ToString().find("TRUE_RIG has 3 cameras, RIG 4"),
            std::string::npos)
      << s;

  s = Write(dir, sim->nominal_rig(), nullptr, Trajectory{});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.ToString().find("TRUTH is empty"), std::string::npos) << s;

  Trajectory backwards = truth;
  std::swap(backwards.entries[0], backwards.entries[1]);
  s = Write(dir, sim->nominal_rig(), nullptr, backwards);
  ASSERT_FALSE(s.ok());
  EXPECT_FALSE(fs::exists(dir / "frames.txt")) << "written despite " << s;

  NodeRunner no_dir("type: sim/WriteGroundTruth\n", Registry());
  EXPECT_FALSE(no_dir.status().ok());
  EXPECT_NE(no_dir.status().ToString().find("dir"), std::string::npos)
      << no_dir.status();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rir::sim
