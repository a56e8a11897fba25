// MarkModelFreeSpace on the analytic box room (background_test_scene.h):
// the model is built from views of the room with its movable box, then a
// test view shows a new card in mid-air. The card's unlabelled pixels are
// known free; the box that stayed (its surface never carved) and the walls
// (occupied) are not; labelled pixels, pixels a keyframe saw as surface
// and pixels at the rendered structure's depth are left alone.

#include <gtest/gtest.h>

#include "engine/vision/place/background_model.h"
#include "engine/vision/place/background_render.h"
#include "engine/vision/place/background_test_scene.h"
#include "plugins/recognition/pipeline/label_frame.h"

namespace rir::recognition {
namespace {

using namespace background_test;

double Share(const cv::Mat& free_space, const cv::Mat& mask) {
  const int n = cv::countNonZero(mask);
  return n == 0 ? 0.0 : cv::countNonZero(free_space & mask) / double(n);
}

TEST(MarkModelFreeSpace, ANewObjectInFreeSpaceButNotAStayedOneOrAWall) {
  StatusOr<BackgroundModel> built =
      BuildRoomModel(0.05, /*with_labels=*/true, "model_free_space_test");
  ASSERT_TRUE(built.ok()) << built.status();
  const BackgroundModel& model = *built;
  const Camera cam = TestCamera();
  // From the room's west side towards the box and the east wall.
  const Rigid3d pose = LookPose(Eigen::Vector3d(0.8, 1.5, 1.0), 0.0, -0.35);
  cv::Mat depth, truth, color;
  RenderRoom(cam, pose, /*with_box=*/true, &depth, &truth, &color);
  // A new card 0.8 m in front of the camera, upper right of the view.
  const cv::Rect card(420, 60, 80, 60);
  depth(card).setTo(0.8f);
  // Nothing labelled but the left quarter (a label there is kept).
  cv::Mat labels = cv::Mat::zeros(depth.size(), CV_32SC1);
  const cv::Rect left(0, 0, 160, 480);
  truth(left).copyTo(labels(left));
  cv::Mat card_mask = cv::Mat::zeros(depth.size(), CV_8UC1);
  card_mask(card).setTo(1);
  cv::Mat unlabelled = labels == 0;
  cv::Mat box = (truth == 2) & unlabelled & (card_mask == 0);
  cv::Mat wall = (truth == 1) & unlabelled & (card_mask == 0);
  ASSERT_GT(cv::countNonZero(box), 2000);  // the box is in view

  LabelFrameOptions o;
  cv::Mat free_space = cv::Mat::zeros(depth.size(), CV_8UC1);
  const int64_t added = MarkModelFreeSpace(
      model, cam, pose, depth, labels, cv::Mat(), cv::Mat(), o, &free_space);
  EXPECT_EQ(added, cv::countNonZero(free_space));
  EXPECT_GT(Share(free_space, card_mask), 0.95);
  EXPECT_LT(Share(free_space, box), 0.01);
  EXPECT_LT(Share(free_space, wall), 0.01);
  EXPECT_EQ(cv::countNonZero(free_space(left)), 0);  // labelled: untouched

  // A block per query gives the same answer here as every pixel.
  o.free_step_px = 1;
  cv::Mat every = cv::Mat::zeros(depth.size(), CV_8UC1);
  MarkModelFreeSpace(model, cam, pose, depth, labels, cv::Mat(), cv::Mat(), o,
                     &every);
  EXPECT_GT(Share(every, card_mask), 0.95);
  EXPECT_LT(cv::countNonZero(every != free_space), 0.01 * card.area());

  // Where a keyframe saw a surface (the card, in a keyframe a fold
  // added), the model is not asked.
  cv::Mat seen = card_mask.clone();
  cv::Mat kept = cv::Mat::zeros(depth.size(), CV_8UC1);
  MarkModelFreeSpace(model, cam, pose, depth, labels, seen, cv::Mat(), o,
                     &kept);
  EXPECT_EQ(cv::countNonZero(kept & card_mask), 0);

  // With the model's render: the card stands well in front of the wall it
  // hides and stays free; where the render puts a surface at the card's
  // own depth, the card is that surface, not free space.
  const BackgroundRenderer renderer(model);
  BackgroundRender render;
  renderer.Render(cam, pose, &render);
  cv::Mat in_front = cv::Mat::zeros(depth.size(), CV_8UC1);
  MarkModelFreeSpace(model, cam, pose, depth, labels, cv::Mat(), render.depth,
                     o, &in_front);
  EXPECT_GT(Share(in_front, card_mask), 0.95);
  cv::Mat at_card = render.depth.clone();
  at_card(card).setTo(0.81f);
  cv::Mat on_surface = cv::Mat::zeros(depth.size(), CV_8UC1);
  MarkModelFreeSpace(model, cam, pose, depth, labels, cv::Mat(), at_card, o,
                     &on_surface);
  EXPECT_EQ(cv::countNonZero(on_surface & card_mask), 0);
}

}  // namespace
}  // namespace rir::recognition
