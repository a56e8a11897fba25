// sources/CollectSequence: a frame stream becomes a re-readable sequence
// with the frames' ticks, timestamps and ground-truth poses; frames whose
// images do not match the rig are refused.

#include <gtest/gtest.h>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/vision/io/frame_sequence.h"

namespace rir::sources {
namespace {

class CollectSequenceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load("sources", NodeRegistry::Global());
    ASSERT_TRUE(info.ok()) << info.status();
  }
  static Rig OneCamera() {
    Camera cam;
    cam.name = "cam0";
    cam.width = 4;
    cam.height = 3;
    Rig rig;
    rig.cameras.push_back(cam);
    return rig;
  }
  static RigFrame Frame(int64_t tick, double x_m) {
    RigFrame f;
    f.tick = tick;
    f.timestamp_s = 0.5 * static_cast<double>(tick);
    RgbdImage image;
    image.color = cv::Mat(3, 4, CV_8UC3, cv::Scalar(tick, 0, 0));
    image.depth = cv::Mat(3, 4, CV_32FC1, cv::Scalar(1.0f));
    f.images.push_back(image);
    Rigid3d pose;
    pose.translation = Eigen::Vector3d(x_m, 0, 0);
    f.world_from_base = pose;
    return f;
  }
};

TEST_F(CollectSequenceTest, FramesAreReadBackByIndex) {
  NodeRunner runner("type: sources/CollectSequence");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  for (int64_t tick : {0, 2, 5}) {
    runner.AddInput("FRAMES", Packet::Make(Frame(tick, 0.1 * tick), tick,
                                           0.5 * static_cast<double>(tick)));
  }
  runner.SetSide("RIG", Packet::Make(OneCamera()));
  const Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  const FrameSequence& seq =
      *runner.Outputs("SEQUENCE").at(0).Get<FrameSequence>().value();
  ASSERT_EQ(seq.size(), 3);
  EXPECT_EQ(seq.tick(2), 5);
  EXPECT_EQ(seq.timestamp_s(1), 1.0);
  EXPECT_EQ(seq.IndexOfTick(2), 1);
  EXPECT_EQ(seq.IndexOfTick(3), -1);
  EXPECT_EQ(seq.path(), "");
  std::optional<Rigid3d> pose = seq.world_from_camera(2, 0);
  ASSERT_TRUE(pose.has_value());
  EXPECT_DOUBLE_EQ(pose->translation.x(), 0.5);
  StatusOr<std::shared_ptr<const RigFrame>> frame = seq.Read(1);
  ASSERT_TRUE(frame.ok()) << frame.status();
  EXPECT_EQ((*frame)->images[0].color.at<cv::Vec3b>(0, 0)[0], 2);
  EXPECT_FALSE(seq.Read(3).ok());
  EXPECT_EQ(runner.counters().at("frames"), 3);
}

TEST_F(CollectSequenceTest, FramesWithTheWrongCameraCountAreRefused) {
  NodeRunner runner("type: sources/CollectSequence");
  RigFrame two = Frame(0, 0.0);
  two.images.push_back(two.images[0]);
  runner.AddInput("FRAMES", Packet::Make(two, 0, 0.0));
  runner.SetSide("RIG", Packet::Make(OneCamera()));
  const Status run = runner.Run();
  EXPECT_FALSE(run.ok());
  EXPECT_NE(run.ToString().find("tick 0: 2 images for a rig of 1 cameras"),
            std::string::npos)
      << run;
}

}  // namespace
}  // namespace rir::sources
