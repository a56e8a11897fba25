// annotation/ReadSfm: a folder as sfm/WriteSfm leaves it is read back to the
// poses and rig that were written, and every way the folder can be wrong
// (missing file, bad line, a tick of the sequence without a pose, another
// sequence's run, another rig) is an error naming the file and what is
// wrong.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/runtime/node_runner.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/rig_sequence_writer.h"
#include "engine/vision/io/trajectory_io.h"
#include "plugins/annotation/test_scene.h"

namespace rir::annotation {
namespace {

namespace fs = std::filesystem;
using testing::Box;
using testing::LookAt;
using testing::RenderFrame;
using testing::TestRig;

constexpr int kFrames = 8;

class ReadSfmTest : public testing::AnnotationNodeTest {
 protected:
  ReadSfmTest() : AnnotationNodeTest("rir_read_sfm") {}

  void SetUp() override {
    AnnotationNodeTest::SetUp();
    const Rig rig = TestRig();
    const std::vector<Box> boxes = {
        Box{{2.0, -1.0, 0.0}, {2.2, 1.0, 1.5}, 1, {90, 140, 200}}};
    auto writer = RigSequenceWriter::Create(Seq(), rig);
    ASSERT_TRUE(writer.ok()) << writer.status();
    for (int i = 0; i < kFrames; ++i) {
      const Rigid3d pose = LookAt({0.0, 0.05 * i, 1.0}, {2.0, 0.0, 0.7});
      RigFrame frame = RenderFrame(boxes, rig, pose, i);
      ASSERT_TRUE((*writer)->Write(frame).ok());
      // "SfM" poses: 1 cm off the truth, so that reading the truth instead
      // would be seen.
      Rigid3d sfm_pose = pose;
      sfm_pose.translation.x() += 0.01;
      trajectory_.entries.push_back({frame.timestamp_s, sfm_pose});
    }
    ASSERT_TRUE((*writer)->Finish().ok());
    // SfM stamps its poses with the frames' timestamps as the reader gives
    // them (frames.txt keeps 6 decimals).
    auto reader = OpenDataset(Seq(), {});
    ASSERT_TRUE(reader.ok()) << reader.status();
    for (int i = 0; i < kFrames; ++i) {
      trajectory_.entries[i].timestamp_s = (*reader)->timestamp_s(i);
    }
    rig_ = rig;
    rig_.cameras[0].fx = 121.25;  // "calibrated"
    fs::create_directories(Sfm());
    WriteFolder(trajectory_, rig_);
  }

  std::string Seq() const { return (dir_ / "seq").string(); }
  std::string Sfm() const { return (dir_ / "sfm").string(); }

  void WriteFolder(const Trajectory& t, const Rig& rig) const {
    ASSERT_TRUE(WriteTumTrajectory(t, Sfm() + "/trajectory.txt").ok());
    ASSERT_TRUE(WriteRigYaml(rig, Sfm() + "/rig.yaml").ok());
  }
  void WriteText(const std::string& file, const std::string& text) const {
    std::ofstream(Sfm() + "/" + file) << text;
  }

  // Runs the node on the folder, checked against the sequence at `stride`
  // (stride 0: SEQUENCE unconnected).
  Status Run(int stride, NodeRunner** out = nullptr) {
    runner_ = std::make_unique<NodeRunner>(
        "type: annotation/ReadSfm\nparams: {dir: " + Sfm() + "}");
    if (!runner_->status().ok()) return runner_->status();
    if (stride > 0) {  // the sequence as a source at `stride` offers it
      DatasetOptions options;
      options.stride = stride;
      RIR_ASSIGN_OR_RETURN(std::unique_ptr<DatasetReader> reader,
                           OpenDataset(Seq(), options));
      runner_->SetSide("SEQUENCE",
                       Packet::FromShared<FrameSequence>(
                           MakeDatasetSequence(std::move(reader), options)));
    }
    if (out != nullptr) *out = runner_.get();
    return runner_->Run();
  }

  Trajectory trajectory_;
  Rig rig_;
  std::unique_ptr<NodeRunner> runner_;
};

TEST_F(ReadSfmTest, EmitsWhatWriteSfmWrote) {
  NodeRunner* runner = nullptr;
  const Status status = Run(1, &runner);
  ASSERT_TRUE(status.ok()) << status;
  const Trajectory& t =
      *runner->Outputs("TRAJECTORY").at(0).Get<Trajectory>().value();
  ASSERT_EQ(t.entries.size(), trajectory_.entries.size());
  for (size_t i = 0; i < t.entries.size(); ++i) {
    const Trajectory::Entry& want = trajectory_.entries[i];
    EXPECT_EQ(t.entries[i].timestamp_s, want.timestamp_s) << i;  // exact
    // The TUM text keeps 9 decimals.
    EXPECT_LT((t.entries[i].pose.translation - want.pose.translation).norm(),
              1e-8)
        << i;
    EXPECT_LT(RotationDistanceDeg(t.entries[i].pose, want.pose), 1e-6) << i;
  }
  const Rig& rig = *runner->Outputs("CALIBRATED_RIG").at(0).Get<Rig>().value();
  ASSERT_EQ(rig.cameras.size(), 1u);
  EXPECT_EQ(rig.cameras[0].fx, 121.25);
  EXPECT_EQ(runner->counters().at("poses"), kFrames);
  EXPECT_EQ(runner->counters().at("frames_with_pose"), kFrames);
  EXPECT_EQ(runner->counters().at("frames_interpolated"), 0);
  // Without a sequence nothing is checked and the same is emitted.
  ASSERT_TRUE(Run(0, &runner).ok());
  EXPECT_EQ(runner->Outputs("TRAJECTORY")
                .at(0)
                .Get<Trajectory>()
                .value()
                ->entries.size(),
            trajectory_.entries.size());
}

// SfM on every 2nd frame, poses used on every frame: the frames between are
// interpolated (as the annotation nodes do) and counted; the other way
// round every frame has its own pose.
TEST_F(ReadSfmTest, StridesOfSfmAndAnnotationMayDiffer) {
  Trajectory every_second;
  for (size_t i = 0; i < trajectory_.entries.size(); i += 2) {
    every_second.entries.push_back(trajectory_.entries[i]);
  }
  WriteFolder(every_second, rig_);
  NodeRunner* runner = nullptr;
  // Frame 7 lies after the last pose (frame 6): unplaced.
  Status status = Run(1, &runner);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(runner->counters().at("frames_unplaced"), 1);
  every_second.entries.push_back(trajectory_.entries.back());
  WriteFolder(every_second, rig_);
  status = Run(1, &runner);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(runner->counters().at("frames_with_pose"), 5);
  EXPECT_EQ(runner->counters().at("frames_interpolated"), 3);
  EXPECT_EQ(runner->counters().at("frames_unplaced"), 0);
  WriteFolder(trajectory_, rig_);
  ASSERT_TRUE(Run(3, &runner).ok());
  EXPECT_EQ(runner->counters().at("frames_with_pose"), 3);  // 0, 3, 6
  EXPECT_EQ(runner->counters().at("frames_interpolated"), 0);
}

TEST_F(ReadSfmTest, MissingFilesAreNamed) {
  fs::remove(Sfm() + "/rig.yaml");
  Status status = Run(1);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.ToString().find("param dir"), std::string::npos) << status;
  EXPECT_NE(status.ToString().find(Sfm() + "/rig.yaml"), std::string::npos)
      << status;
  fs::remove(Sfm() + "/trajectory.txt");
  status = Run(0);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.ToString().find(Sfm() + "/trajectory.txt: no such file"),
            std::string::npos)
      << status;
}

TEST_F(ReadSfmTest, BadLinesAreNamedByFileAndLine) {
  // Line 1 is a comment; line 4 lacks qw.
  WriteText("trajectory.txt",
            "# world_from_base\n"
            "0.000000 0 0 1 0 0 0 1\n"
            "0.033333 0 0.05 1 0 0 0 1\n"
            "0.066667 0 0.1 1 0 0 0\n");
  Status status = Run(0);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.ToString().find("trajectory.txt:4: expected 8 columns"),
            std::string::npos)
      << status;
  WriteText("trajectory.txt", "# nothing placed\n");
  status = Run(0);
  EXPECT_NE(status.ToString().find("trajectory.txt: no poses"),
            std::string::npos)
      << status;
  WriteFolder(trajectory_, rig_);
  std::string rig_text = FormatRigYaml(rig_);
  rig_text.replace(rig_text.find("fx: "), 4, "fx: -");
  WriteText("rig.yaml", rig_text);
  status = Run(0);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.ToString().find("rig.yaml:"), std::string::npos) << status;
  EXPECT_NE(status.ToString().find("fx"), std::string::npos) << status;
}

// SfM did not place the last frames: they are counted as unplaced (the
// annotation nodes skip them) and named with their time and the file.
TEST_F(ReadSfmTest, TickWithoutPoseIsCountedAndNamed) {
  Trajectory t = trajectory_;
  t.entries.resize(kFrames - 2);
  WriteFolder(t, rig_);
  NodeRunner* runner = nullptr;
  ASSERT_TRUE(Run(1, &runner).ok());
  EXPECT_EQ(runner->counters().at("frames_unplaced"), 2);
  EXPECT_EQ(runner->counters().at("frames_with_pose"), kFrames - 2);
  ASSERT_FALSE(runner->statuses().empty());
  EXPECT_NE(runner->statuses().back().find(
                Sfm() + "/trajectory.txt: no pose for 2 of 8 frames"),
            std::string::npos)
      << runner->statuses().back();
  EXPECT_NE(runner->statuses().back().find("ticks 6 (t = 0.2"),
            std::string::npos)
      << runner->statuses().back();
  // At stride 2 the sequence's tick 3 is dataset frame 6.
  ASSERT_TRUE(Run(2, &runner).ok());
  EXPECT_NE(runner->statuses().back().find("ticks 3 (t = 0.2"),
            std::string::npos)
      << runner->statuses().back();
}

TEST_F(ReadSfmTest, AnotherSequencesRunIsRefused) {
  // Every frame is within 0.2 s of a pose, but no pose is at a frame's
  // timestamp: the poses are not of these frames.
  Trajectory shifted = trajectory_;
  for (Trajectory::Entry& e : shifted.entries) e.timestamp_s += 0.01;
  shifted.entries.insert(shifted.entries.begin(), {0.0 - 0.02, Rigid3d()});
  WriteFolder(shifted, rig_);
  Status status = Run(1);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.ToString().find("another sequence"), std::string::npos)
      << status;
  // A rig with other cameras is named with the camera.
  Rig other = rig_;
  other.cameras[0].name = "cam1";
  WriteFolder(trajectory_, other);
  status = Run(1);
  EXPECT_NE(status.ToString().find("rig.yaml: cameras[0] (cam1): the rig of"),
            std::string::npos)
      << status;
  other = rig_;
  other.cameras[0].width = 320;
  WriteFolder(trajectory_, other);
  status = Run(1);
  EXPECT_NE(status.ToString().find("320x120 images"), std::string::npos)
      << status;
}

}  // namespace
}  // namespace rir::annotation
