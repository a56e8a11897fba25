// background/BuildBackground on the box room of
// engine/vision/place/background_test_scene.h: twelve frames with label
// maps on disk (PropagateLabels' layout) and one without; the node writes
// the pair of files, emits their records, and skips the unlabelled frame.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/rig_sequence_writer.h"
#include "engine/vision/place/background_model.h"
#include "engine/vision/place/background_test_scene.h"

namespace rir {
namespace {

namespace fs = std::filesystem;
using namespace background_test;

class BuildBackgroundTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load("background", NodeRegistry::Global());
    ASSERT_TRUE(info.ok()) << info.status();
  }
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rir_build_background_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "labels" / "cam0");
    ASSERT_TRUE(
        WriteInstanceTable(TestInstances(), (dir_ / "instances.yaml").string())
            .ok());
    rig_.cameras = {TestCamera()};
    for (int i = 0; i < 13; ++i) {
      RigFrame f;
      f.tick = i;
      f.timestamp_s = i * 0.1;
      const Rigid3d pose = LookPose(Eigen::Vector3d(2.0, 1.5, 1.2),
                                    i * M_PI / 6, i % 2 ? -0.6 : 0.2);
      f.world_from_base = pose;
      f.world_from_camera = {pose};
      RgbdImage image;
      cv::Mat labels;
      RenderRoom(rig_.cameras[0], pose, true, &image.depth, &labels,
                 &image.color);
      f.images = {image};
      f.labels = {LabelMap{labels}};
      if (i < 12) {  // frame 12 has no label map
        char name[32];
        std::snprintf(name, sizeof(name), "%06d.png", i);
        ASSERT_TRUE(
            WriteLabelImage((dir_ / "labels" / "cam0" / name).string(), labels)
                .ok());
      }
      frames_.push_back(f);
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Runs the node on the in-memory frames and the label files on disk.
  Status RunOnLabelledFrames(NodeRunner& runner) const {
    runner.SetSide("SEQUENCE", InMemorySequencePacket(rig_, frames_).value());
    runner.SetSide("RIG", Packet::Make(rig_));
    runner.SetSide("LABELS", Packet::Make(LabelFiles()));
    return runner.Run();
  }
  ArtifactList LabelFiles() const {
    ArtifactList files;
    files.items.push_back(
        {"labels", (dir_ / "labels").string(), true, "", "", 12});
    files.items.push_back(
        {"instances", (dir_ / "instances.yaml").string(), false, "", "", -1});
    return files;
  }
  fs::path dir_;
  Rig rig_;
  std::vector<RigFrame> frames_;
};

TEST_F(BuildBackgroundTest, WritesTheModelAndItsRecords) {
  const std::string bt = (dir_ / "place" / "background.bt").string();
  NodeRunner runner("type: background/BuildBackground\nparams: {bt_path: " +
                    bt + ", resolution_m: 0.05, pixel_stride: 4}");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  const Status run = RunOnLabelledFrames(runner);
  ASSERT_TRUE(run.ok()) << run;
  EXPECT_EQ(runner.counters().at("images"), 12);
  EXPECT_EQ(runner.counters().at("skipped_unlabelled_images"), 1);
  ASSERT_EQ(runner.Outputs("ARTIFACTS").size(), 1u);
  const ArtifactList& files =
      *runner.Outputs("ARTIFACTS")[0].Get<ArtifactList>().value();
  const Artifact* tree = files.Find("background");
  const Artifact* labels = files.Find("background_labels");
  ASSERT_NE(tree, nullptr);
  ASSERT_NE(labels, nullptr);
  EXPECT_EQ(tree->path, bt);
  EXPECT_EQ(labels->path, (dir_ / "place" / "background_labels.bin").string());
  StatusOr<BackgroundModel> model = LoadBackground(tree->path, labels->path);
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(static_cast<int64_t>(model->leaves().size()), tree->count);
  EXPECT_GT(tree->count, 1000);
  EXPECT_EQ(model->made_by(), "background/BuildBackground");
  EXPECT_EQ(model->Query(Eigen::Vector3d(2.0, 1.0, 1.2)),
            BackgroundSpace::kFree);
  EXPECT_EQ(model->Query(Eigen::Vector3d(4.0, 1.5, 1.2)),
            BackgroundSpace::kOccupied);
  for (const BackgroundLeaf& l : model->leaves()) ASSERT_EQ(l.instance, 1);
}

TEST_F(BuildBackgroundTest, FrameStrideTakesEveryKthFrame) {
  NodeRunner runner("type: background/BuildBackground\nparams: {bt_path: " +
                    (dir_ / "s.bt").string() +
                    ", resolution_m: 0.05, pixel_stride: 4, frame_stride: 3}");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  const Status run = RunOnLabelledFrames(runner);
  ASSERT_TRUE(run.ok()) << run;
  // Frames 0, 3, 6, 9 and 12; 12 has no label map.
  EXPECT_EQ(runner.counters().at("images"), 4);
  EXPECT_EQ(runner.counters().at("skipped_unlabelled_images"), 1);
}

// LABELS unconnected, the sequence on disk with ground-truth labels and
// instances.yaml: the movable box stays out of the model, as with LABELS.
TEST_F(BuildBackgroundTest, UnconnectedLabelsTakeTheGroundTruth) {
  const std::string seq = (dir_ / "seq").string();
  {
    StatusOr<std::unique_ptr<RigSequenceWriter>> w =
        RigSequenceWriter::Create(seq, rig_);
    ASSERT_TRUE(w.ok()) << w.status();
    ASSERT_TRUE((*w)->WriteInstances(TestInstances()).ok());
    for (const RigFrame& f : frames_) ASSERT_TRUE((*w)->Write(f).ok());
    ASSERT_TRUE((*w)->Finish().ok());
  }
  StatusOr<std::unique_ptr<DatasetReader>> reader = OpenDataset(seq, {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  const std::string bt = (dir_ / "t.bt").string();
  NodeRunner runner("type: background/BuildBackground\nparams: {bt_path: " +
                    bt + ", resolution_m: 0.05, pixel_stride: 4}");
  runner.SetSide("SEQUENCE", Packet::FromShared<FrameSequence>(
                                 MakeDatasetSequence(std::move(*reader), {})));
  runner.SetSide("RIG", Packet::Make(rig_));
  const Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  EXPECT_EQ(runner.counters().at("images"), 13);
  StatusOr<BackgroundModel> model =
      LoadBackground(bt, (dir_ / "t_labels.bin").string());
  ASSERT_TRUE(model.ok()) << model.status();
  for (const BackgroundLeaf& l : model->leaves()) ASSERT_EQ(l.instance, 1);
}

TEST_F(BuildBackgroundTest, LabelsOfAnotherTableFailNamingTheImage) {
  InstanceTable only_box;
  only_box.instances[2] = TestInstances().instances.at(2);
  ASSERT_TRUE(
      WriteInstanceTable(only_box, (dir_ / "instances.yaml").string()).ok());
  NodeRunner runner("type: background/BuildBackground\nparams: {bt_path: " +
                    (dir_ / "b.bt").string() + "}");
  const Status run = RunOnLabelledFrames(runner);
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.ToString().find("label 1 of camera cam0 is not in the "
                                "instance table"),
            std::string::npos)
      << run;
  EXPECT_NE(run.ToString().find("cam0/000000"), std::string::npos) << run;
  EXPECT_FALSE(fs::exists(dir_ / "b.bt"));
}

}  // namespace
}  // namespace rir
