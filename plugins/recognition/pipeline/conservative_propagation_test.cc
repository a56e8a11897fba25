#include "plugins/recognition/pipeline/conservative_propagation.h"

#include <gtest/gtest.h>

#include <random>

namespace rir::recognition {
namespace {

// A wall at 2 m (id 1, grey), a known movable object (id 2, red, with its
// library box) whose front face is at 1.5 m, a new red object of the same
// depth touching it on the right (truth 0: the planted trap), and a 4 px
// wide blue pole at 1.8 m (id 3, thin). Fronto-parallel faces, noisy
// colour and depth, 640x480.
struct Scene {
  Camera camera;
  RgbdImage image;
  cv::Mat truth;  // CV_32SC1
  cv::Rect known{200, 150, 80, 100}, fresh{280, 170, 60, 80},
      pole{450, 50, 4, 350};
  std::map<int32_t, PosedBox> boxes;

  Scene() {
    camera.name = "cam0";
    std::mt19937 rng(7);
    std::normal_distribution<float> colour_noise(0.f, 3.f),
        depth_noise(0.f, 0.001f);
    const cv::Size size(camera.width, camera.height);
    image.color.create(size, CV_8UC3);
    image.depth.create(size, CV_32FC1);
    truth = cv::Mat(size, CV_32SC1, cv::Scalar(1));
    for (int v = 0; v < size.height; ++v) {
      for (int u = 0; u < size.width; ++u) {
        const cv::Point p(u, v);
        cv::Vec3f bgr(150, 150, 150);
        float z = 2.0f;
        if (known.contains(p) || fresh.contains(p)) {
          bgr = cv::Vec3f(40, 40, 200);
          z = 1.5f;
          truth.at<int32_t>(p) = known.contains(p) ? 2 : 0;
        } else if (pole.contains(p)) {
          bgr = cv::Vec3f(200, 60, 30);
          z = 1.8f;
          truth.at<int32_t>(p) = 3;
        }
        for (int c = 0; c < 3; ++c) {
          image.color.at<cv::Vec3b>(p)[c] =
              cv::saturate_cast<uint8_t>(bgr[c] + colour_noise(rng));
        }
        image.depth.at<float>(p) = z + depth_noise(rng);
      }
    }
    // The known object's box: its front face's extent, 0.1 m deep.
    auto at = [&](double u, double v, double z) {
      return Eigen::Vector3d(z * (u - camera.cx) / camera.fx,
                             z * (v - camera.cy) / camera.fy, z);
    };
    const Eigen::Vector3d lo = at(known.x - 0.5, known.y - 0.5, 1.5);
    const Eigen::Vector3d hi =
        at(known.x + known.width - 0.5, known.y + known.height - 0.5, 1.6);
    PosedBox box;
    box.world_from_object.translation = (lo + hi) / 2.0;
    box.size_m = Eigen::Vector3d(hi.x() - lo.x(), hi.y() - lo.y(), 0.1);
    boxes[2] = box;
  }

  PropagationPriors Priors() const {
    PropagationPriors p;
    p.boxes = boxes;
    p.unmovable = {1};
    return p;
  }

  // What recognition gives: the truth with a 2 px band of the object
  // spilled onto the wall, a 30x30 hole in the object (an occluder in
  // training) and nothing on the new object.
  cv::Mat Recognised() const {
    cv::Mat l = truth.clone();
    cv::Rect spill(known.x - 2, known.y - 2, known.width + 2, known.height + 4);
    l(spill & cv::Rect(0, 0, l.cols, l.rows)).setTo(2);
    l(fresh).setTo(0);
    l(cv::Rect(known.x + 25, known.y + 35, 30, 30)).setTo(0);
    return l;
  }
};

int64_t CountWhere(const cv::Mat& labels, const cv::Rect& roi, int32_t id) {
  int64_t count = 0;
  for (int v = roi.y; v < roi.y + roi.height; ++v) {
    for (int u = roi.x; u < roi.x + roi.width; ++u) {
      count += labels.at<int32_t>(v, u) == id;
    }
  }
  return count;
}

TEST(ConservativePropagation, FillsHolesMendsBoundariesAndStopsAtTheTrap) {
  Scene s;
  PropagationStats stats;
  StatusOr<cv::Mat> out = PropagateConservatively(
      s.camera, Rigid3d(), s.image, s.Recognised(), cv::Mat(), s.Priors(),
      PropagationOptions{}, &stats);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  // The new object touching the known red one stays unlabelled but for
  // the box margin's band (1 cm: 4 px at 1.5 m).
  EXPECT_EQ(CountWhere(*out, s.fresh, 1), 0);
  EXPECT_LE(CountWhere(*out, s.fresh, 2), 4 * s.fresh.height);
  EXPECT_EQ(CountWhere(*out,
                       cv::Rect(s.fresh.x + 4, s.fresh.y, s.fresh.width - 4,
                                s.fresh.height),
                       0),
            (s.fresh.width - 4) * s.fresh.height);
  // The hole the occluder left is filled with the object's label.
  const cv::Rect hole(s.known.x + 25, s.known.y + 35, 30, 30);
  EXPECT_EQ(CountWhere(*out, hole, 2), hole.area());
  // The band spilled onto the wall is the wall again: every pixel outside
  // the new object but a handful agrees with the truth.
  int64_t wrong = 0;
  for (int v = 0; v < out->rows; ++v) {
    for (int u = 0; u < out->cols; ++u) {
      const bool bad = !s.fresh.contains(cv::Point(u, v)) &&
                       out->at<int32_t>(v, u) != s.truth.at<int32_t>(v, u);
      wrong += bad;
    }
  }
  EXPECT_LE(wrong, 20) << "of " << out->total();
  EXPECT_GT(stats.grown_pixels, 900);  // the hole and the eroded bands
  EXPECT_GT(stats.hard_pixels, 0);
}

TEST(ConservativePropagation, AThinObjectSurvivesTheErosion) {
  Scene s;
  PropagationStats stats;
  StatusOr<cv::Mat> out =
      PropagateConservatively(s.camera, Rigid3d(), s.image, s.truth, cv::Mat(),
                              s.Priors(), PropagationOptions{}, &stats);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(CountWhere(*out, s.pole, 3), s.pole.area());
  EXPECT_GE(stats.thin_pixels, s.pole.area());
}

TEST(ConservativePropagation, WithoutTheBoxTheTrapIsCovered) {
  // The control: colour, normal and depth alone cannot tell the new object
  // from the known one here; the posed box is what stops the growth.
  Scene s;
  StatusOr<cv::Mat> out =
      PropagateConservatively(s.camera, Rigid3d(), s.image, s.Recognised(),
                              cv::Mat(), {}, PropagationOptions{}, nullptr);
  ASSERT_TRUE(out.ok());
  EXPECT_GT(CountWhere(*out, s.fresh, 2), s.fresh.area() / 2);
}

TEST(ConservativePropagation, ANewObjectOfAnotherColourIsNotCovered) {
  Scene s;
  s.image.color(s.fresh).setTo(cv::Scalar(40, 200, 40));  // green, no box
  StatusOr<cv::Mat> out =
      PropagateConservatively(s.camera, Rigid3d(), s.image, s.Recognised(),
                              cv::Mat(), {}, PropagationOptions{}, nullptr);
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(CountWhere(*out, s.fresh, 0), s.fresh.area());
}

TEST(ConservativePropagation, KnownFreeSpaceTakesNoUnmovableLabel) {
  // A wall-grey new object 10 cm in front of the wall, with a depth step
  // the options let through: only the free-space evidence (the keyframes
  // saw the wall behind it) keeps the wall's label off it.
  Scene s;
  const cv::Rect patch(420, 300, 80, 80);
  s.image.color(patch).setTo(cv::Scalar(150, 150, 150));
  s.image.depth(patch).setTo(1.9);
  cv::Mat labels = s.truth.clone();
  labels(patch).setTo(0);
  cv::Mat free_space = cv::Mat::zeros(labels.size(), CV_8UC1);
  free_space(patch).setTo(1);
  PropagationOptions o;
  o.max_depth_step = 0.2;
  StatusOr<cv::Mat> with = PropagateConservatively(
      s.camera, Rigid3d(), s.image, labels, free_space, s.Priors(), o, nullptr);
  StatusOr<cv::Mat> without = PropagateConservatively(
      s.camera, Rigid3d(), s.image, labels, cv::Mat(), s.Priors(), o, nullptr);
  ASSERT_TRUE(with.ok() && without.ok());
  EXPECT_EQ(CountWhere(*with, patch, 0), patch.area());
  EXPECT_GT(CountWhere(*without, patch, 1), patch.area() / 2);
}

TEST(ConservativePropagation, BadInputsAreErrors) {
  Scene s;
  cv::Mat small(10, 10, CV_32SC1, cv::Scalar(0));
  EXPECT_FALSE(PropagateConservatively(s.camera, Rigid3d(), s.image, small,
                                       cv::Mat(), s.Priors(),
                                       PropagationOptions{}, nullptr)
                   .ok());
  PropagationOptions bad;
  bad.max_depth_step = 0;
  StatusOr<cv::Mat> out =
      PropagateConservatively(s.camera, Rigid3d(), s.image, s.truth, cv::Mat(),
                              s.Priors(), bad, nullptr);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.status().message().find("max_depth_step"), std::string::npos);
}

}  // namespace
}  // namespace rir::recognition
