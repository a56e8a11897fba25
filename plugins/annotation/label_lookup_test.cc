// LookUpLabels on ray-cast scenes with exact depth: identity, a floor seen
// at a grazing angle (where the forward warp lost votes), occlusion, colour
// disagreement and bad inputs.

#include "engine/vision/labels/label_lookup.h"

#include <gtest/gtest.h>

#include "engine/vision/geometry/surface_normals.h"
#include "plugins/annotation/test_scene.h"

namespace rir::annotation {
namespace {

using testing::Box;
using testing::LookAt;
using testing::RenderFrame;
using testing::TestRig;

LookupView ViewOf(const RigFrame& frame, const Rig& rig, bool labels) {
  LookupView v;
  v.camera = &rig.cameras[0];
  v.world_from_camera = *frame.world_from_base;
  v.depth_m = frame.images[0].depth;
  v.color = frame.images[0].color;
  if (labels) v.labels = frame.labels[0]->ids;
  return v;
}

// Transferred pixels, and those whose label differs from the target's truth.
struct Tally {
  int64_t transferred = 0, wrong = 0;
};
Tally Score(const cv::Mat& out, const RigFrame& target) {
  Tally t;
  const cv::Mat& truth = target.labels[0]->ids;
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) {
      const int32_t l = out.at<int32_t>(r, c);
      if (l == 0) continue;
      ++t.transferred;
      t.wrong += l != truth.at<int32_t>(r, c);
    }
  }
  return t;
}

const std::vector<Box> kRoom = {
    Box{{-1.0, -3.0, -0.05}, {6.0, 3.0, 0.0}, 1, {90, 140, 170}},  // floor
    Box{{5.0, -3.0, 0.0}, {5.1, 3.0, 2.5}, 10, {200, 200, 200}},   // wall
    Box{{2.0, -0.5, 0.0}, {2.3, 0.3, 1.6}, 2, {40, 90, 200}},      // pillar
};

TEST(LabelLookupTest, SamePoseTransfersEveryLabelledPixel) {
  const Rig rig = TestRig();
  const RigFrame f =
      RenderFrame(kRoom, rig, LookAt({0, 0, 1.2}, {3, 0, 0.5}), 0);
  cv::Mat out;
  StatusOr<int64_t> n = LookUpLabels(
      ViewOf(f, rig, true), ViewOf(f, rig, false), LookupOptions(), &out);
  ASSERT_TRUE(n.ok()) << n.status();
  EXPECT_EQ(*n, cv::countNonZero(f.labels[0]->ids));
  EXPECT_EQ(cv::countNonZero(out != f.labels[0]->ids), 0);
}

// A low camera sees the floor at grazing angles; the target is 0.4 m to the
// side and 0.3 m forward. Every floor pixel of the target whose point lies
// in the source's field of view and depth range is seen by the source (no
// occluder there), so it must get the floor's label.
TEST(LabelLookupTest, GrazingFloorIsTransferredCompletely) {
  const Rig rig = TestRig();
  const std::vector<Box> floor = {
      Box{{-1.0, -3.0, -0.05}, {12.0, 3.0, 0.0}, 1, {90, 140, 170}}};
  const RigFrame src =
      RenderFrame(floor, rig, LookAt({0, 0, 0.5}, {4, 0, 0}), 0);
  const RigFrame dst =
      RenderFrame(floor, rig, LookAt({0.3, 0.4, 0.5}, {4, 0.4, 0}), 1);
  cv::Mat out;
  ASSERT_TRUE(LookUpLabels(ViewOf(src, rig, true), ViewOf(dst, rig, false),
                           LookupOptions(), &out)
                  .ok());
  const Camera& cam = rig.cameras[0];
  const Rigid3d source_from_world = src.world_from_base->Inverse();
  int64_t in_view = 0, got = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const float d = dst.images[0].depth.at<float>(v, u);
      if (!(d > 0)) continue;
      const Eigen::Vector3d x =
          *dst.world_from_base * Eigen::Vector3d((u - cam.cx) / cam.fx * d,
                                                 (v - cam.cy) / cam.fy * d, d);
      const Eigen::Vector3d p = source_from_world * x;
      const double us = cam.fx * p.x() / p.z() + cam.cx;
      const double vs = cam.fy * p.y() / p.z() + cam.cy;
      // One pixel of margin at the image border, and 4 m before the floor's
      // far edge (x = 12 m): along the silhouette the source has no depth on
      // one side, which is not what this test is about. Up to x = 8 m the
      // depth changes by up to 11 % a pixel.
      if (p.z() < cam.depth_min_m || p.z() > cam.depth_max_m || us < 1 ||
          vs < 1 || us > cam.width - 2 || vs > cam.height - 2 || x.x() > 8.0) {
        continue;
      }
      ++in_view;
      got += out.at<int32_t>(v, u) == 1;
    }
  }
  ASSERT_GT(in_view, 5000);
  // Nearest-pixel depth alone: 95.6 %.
  EXPECT_GE(static_cast<double>(got) / in_view, 0.99)
      << got << " / " << in_view;
  EXPECT_EQ(Score(out, dst).wrong, 0);
}

// The pillar hides part of the wall and floor from the source but not from
// the target: those target pixels project onto the pillar in the source,
// whose depth is nearer, so they get nothing (not the pillar's label).
TEST(LabelLookupTest, OccludedPointsGetNoLabel) {
  const Rig rig = TestRig();
  const RigFrame src =
      RenderFrame(kRoom, rig, LookAt({0, 0, 1.0}, {5, 0, 0.6}), 0);
  const RigFrame dst =
      RenderFrame(kRoom, rig, LookAt({0.5, 1.5, 1.0}, {5, -0.5, 0.6}), 1);
  // No colours: the depth test alone must reject the occluded points.
  LookupView to = ViewOf(dst, rig, false);
  to.color = cv::Mat();
  cv::Mat out;
  ASSERT_TRUE(LookUpLabels(ViewOf(src, rig, true), to, {}, &out).ok());
  const Tally t = Score(out, dst);
  EXPECT_GT(t.transferred, 5000);
  // Where the pillar and the wall stand on the floor both sides of the line
  // have the same depth, and without colour the nearest source pixel may be
  // across it: 35 of 11,000 pixels, all on those two contact lines.
  EXPECT_LE(t.wrong, t.transferred / 200);
  // With an infinite tolerance the occluded points take the pillar's label:
  // the scene does have occlusion.
  LookupOptions loose;
  loose.max_relative_depth_diff = 1e6;
  ASSERT_TRUE(LookUpLabels(ViewOf(src, rig, true), to, loose, &out).ok());
  EXPECT_GT(Score(out, dst).wrong, 500);
}

// Two rooms share a wall: each room's face of it is a separate instance,
// a millimetre apart. A view from the far room sees its own face at the
// depth of the near face, so depth and colour agree; only the facing test
// keeps the far room's wall label off the near room's wall.
TEST(LabelLookupTest, TheOtherFaceOfAWallIsNotSeen) {
  const Rig rig = TestRig();
  const std::vector<Box> rooms = {
      Box{{-1.0, -3.0, -0.05}, {9.0, 3.0, 0.0}, 1, {90, 140, 170}},
      Box{{4.999, -3.0, 0.0}, {5.0, 3.0, 2.5}, 10, {200, 200, 200}},
      Box{{5.0, -3.0, 0.0}, {5.001, 3.0, 2.5}, 11, {200, 200, 200}},
  };
  // The target in the near room looks at its face of the wall; the source
  // stands in the far room and looks back at the other face.
  const RigFrame near =
      RenderFrame(rooms, rig, LookAt({1.0, 0.3, 1.2}, {5, 0, 1.2}), 0);
  const RigFrame far =
      RenderFrame(rooms, rig, LookAt({8.5, -0.4, 1.2}, {5, 0, 1.2}), 1);
  const cv::Mat& truth = near.labels[0]->ids;
  const int64_t near_wall = cv::countNonZero(truth == 10);
  ASSERT_GT(near_wall, 10000);
  ASSERT_EQ(cv::countNonZero(far.labels[0]->ids == 10), 0);
  cv::Mat out, depth_agrees;
  ASSERT_TRUE(LookUpLabels(ViewOf(far, rig, true), ViewOf(near, rig, false), {},
                           &out, &depth_agrees)
                  .ok());
  // Only where the wall meets the floor and the ceiling gap may a normal
  // averaged across the crease let a pixel through.
  EXPECT_LE(cv::countNonZero(out == 11), near_wall / 1000);
  // Depth alone agrees on the wall's pixels that the far view's field
  // reaches: what association weighs a pair's count against.
  EXPECT_GT(cv::countNonZero(depth_agrees & (truth == 10)), near_wall / 4);
  // The test phase's lookup sees none of it either.
  LookupView far_view = ViewOf(far, rig, true);
  SourcePixels px;
  ASSERT_TRUE(LookUpSourcePixels(far_view, ViewOf(near, rig, false),
                                 DepthTolerance{0.0, 0.1}, &px)
                  .ok());
  EXPECT_LE(cv::countNonZero(px.seen & (truth == 10)), near_wall / 1000);
  // Without the target's normals the facing test cannot act; the same test
  // on the source's normals (source_facing) stops the far face instead.
  LookupView near_view = ViewOf(near, rig, false);
  near_view.normals = cv::Mat::zeros(near_view.depth_m.size(), CV_32FC3);
  far_view.normals = SurfaceNormals(*far_view.camera, far_view.depth_m);
  ASSERT_TRUE(LookUpLabels(far_view, near_view, {}, &out).ok());
  EXPECT_GT(cv::countNonZero(out == 11), near_wall / 2);
  LookupOptions source_facing;
  source_facing.source_facing = true;
  ASSERT_TRUE(LookUpLabels(far_view, near_view, source_facing, &out).ok());
  EXPECT_LE(cv::countNonZero(out == 11), near_wall / 1000);
  // A second view from the near room, a step aside, still transfers its
  // wall.
  const RigFrame near2 =
      RenderFrame(rooms, rig, LookAt({1.0, 0.1, 1.3}, {5, 0, 1.2}), 2);
  ASSERT_TRUE(
      LookUpLabels(ViewOf(near2, rig, true), ViewOf(near, rig, false), {}, &out)
          .ok());
  EXPECT_GT(cv::countNonZero(out == 10), near_wall * 95 / 100);
}

// The normal test: a source normal at right angles to the target's stops
// the transfer, an unknown (zero) one or the test off lets it through, and
// depth_agrees marks the same pixels in every case.
TEST(LabelLookupTest, NormalTestNeedsAgreeingNormals) {
  const Rig rig = TestRig();
  const RigFrame f =
      RenderFrame(kRoom, rig, LookAt({0, 0, 1.2}, {3, 0, 0.5}), 0);
  LookupView source = ViewOf(f, rig, true);
  LookupView target = ViewOf(f, rig, false);
  target.normals = SurfaceNormals(*target.camera, target.depth_m);
  LookupOptions options;
  options.max_normal_angle_deg = 45.0;
  cv::Mat out, agrees;
  const auto run = [&]() {
    StatusOr<int64_t> n = LookUpLabels(source, target, options, &out, &agrees);
    EXPECT_TRUE(n.ok()) << n.status();
    return n.ok() ? *n : -1;
  };
  source.normals = target.normals.clone();  // the same normals
  const int64_t all = run();
  ASSERT_GT(all, 10000);
  const int64_t seen = cv::countNonZero(agrees);
  EXPECT_GE(seen, all);
  // Every known normal replaced by one at right angles to it.
  source.normals.forEach<cv::Vec3f>([](cv::Vec3f& n, const int*) {
    if (n == cv::Vec3f()) return;
    cv::Vec3f p = n.cross(cv::Vec3f(1, 0, 0));
    if (cv::norm(p) < 0.5) p = n.cross(cv::Vec3f(0, 1, 0));
    n = p * (1.0f / static_cast<float>(cv::norm(p)));
  });
  // Only pixels without a normal (depth edges, the image border) pass.
  std::vector<cv::Mat> parts;
  cv::split(cv::abs(source.normals), parts);
  const int64_t unknown =
      cv::countNonZero((parts[0] + parts[1] + parts[2]) == 0.0f);
  const int64_t crossed = run();
  EXPECT_LE(crossed, unknown);
  EXPECT_LT(crossed, all / 10);
  EXPECT_EQ(cv::countNonZero(agrees), seen);
  options.max_normal_angle_deg = 180.0;
  EXPECT_EQ(run(), all);
  options.max_normal_angle_deg = 45.0;
  source.normals.setTo(cv::Scalar::all(0));
  EXPECT_EQ(run(), all);
  options.max_normal_angle_deg = 0.0;
  EXPECT_FALSE(LookUpLabels(source, target, options, &out).ok());
}

// LookUpSourcePixels is LookUpLabels' geometry without the colour test:
// where LookUpLabels (no colour) gives a label, the source pixels give the
// same one, and they see no pixel LookUpLabels' depth test rejects.
TEST(LabelLookupTest, SourcePixelsAreTheLookupWithoutColour) {
  const Rig rig = TestRig();
  const RigFrame src =
      RenderFrame(kRoom, rig, LookAt({0, 0, 1.0}, {5, 0, 0.6}), 0);
  const RigFrame dst =
      RenderFrame(kRoom, rig, LookAt({0.5, 1.5, 1.0}, {5, -0.5, 0.6}), 1);
  LookupView to = ViewOf(dst, rig, false);
  to.color = cv::Mat();
  cv::Mat out;
  ASSERT_TRUE(LookUpLabels(ViewOf(src, rig, true), to, {}, &out).ok());
  SourcePixels px;
  StatusOr<int64_t> seen = LookUpSourcePixels(ViewOf(src, rig, true), to,
                                              DepthTolerance{0.03, 0.0}, &px);
  ASSERT_TRUE(seen.ok());
  int64_t labelled = 0, differ = 0, seen_count = 0;
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) {
      const bool s = px.seen.at<uint8_t>(r, c) != 0;
      seen_count += s;
      const int32_t a = out.at<int32_t>(r, c);
      const int32_t b = s ? px.labels.at<int32_t>(r, c) : 0;
      labelled += a != 0;
      differ += a != b;
    }
  }
  EXPECT_EQ(seen_count, *seen);
  EXPECT_GT(labelled, 5000);
  EXPECT_EQ(differ, 0);
  // The tolerance is the larger of the two: adding 0.1 m admits more
  // (near pixels, where 3 % is under 0.1 m), and still not the occluded
  // points behind the pillar (far more than 0.1 m behind it).
  SourcePixels loose;
  seen = LookUpSourcePixels(ViewOf(src, rig, true), to,
                            DepthTolerance{0.03, 0.1}, &loose);
  ASSERT_TRUE(seen.ok());
  EXPECT_GT(*seen, seen_count);
  int64_t wrong = 0;
  const cv::Mat& truth = dst.labels[0]->ids;
  for (int r = 0; r < truth.rows; ++r) {
    for (int c = 0; c < truth.cols; ++c) {
      const int32_t l = loose.labels.at<int32_t>(r, c);
      wrong += loose.seen.at<uint8_t>(r, c) && l != 0 &&
               l != truth.at<int32_t>(r, c);
    }
  }
  EXPECT_LE(wrong, *seen / 100);
  EXPECT_FALSE(LookUpSourcePixels(ViewOf(src, rig, true), to,
                                  DepthTolerance{0.0, 0.0}, &loose)
                   .ok());
}

// Weights count as that many votes; a tie still leaves 0.
TEST(LabelLookupTest, WeightedVoteCountsWeights) {
  const cv::Size size(2, 1);
  const cv::Mat a(size, CV_32SC1, cv::Scalar(7));
  const cv::Mat b(size, CV_32SC1, cv::Scalar(9));
  cv::Mat out;
  EXPECT_EQ(MajorityVote({a, a, b}, 1, size, &out), 2);
  EXPECT_EQ(out.at<int32_t>(0, 0), 7);
  EXPECT_EQ(MajorityVote({a, a, b}, {1, 1, 3}, 1, size, &out), 2);
  EXPECT_EQ(out.at<int32_t>(0, 1), 9);
  EXPECT_EQ(MajorityVote({a, b}, {2, 2}, 1, size, &out), 0);
  EXPECT_EQ(MajorityVote({a, b}, {1, 3}, 4, size, &out), 0);  // 3 < 4
}

TEST(LabelLookupTest, ColourDisagreementBlocksAndNoColourSkipsTheTest) {
  const Rig rig = TestRig();
  const RigFrame src =
      RenderFrame(kRoom, rig, LookAt({0, 0, 1.2}, {3, 0, 0.5}), 0);
  const RigFrame dst =
      RenderFrame(kRoom, rig, LookAt({0.2, 0.2, 1.2}, {3, 0.2, 0.5}), 1);
  LookupView to = ViewOf(dst, rig, false);
  to.color = cv::Scalar(255, 255, 255) - to.color;  // every colour differs
  cv::Mat out;
  StatusOr<int64_t> n = LookUpLabels(ViewOf(src, rig, true), to, {}, &out);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 0);
  to.color = cv::Mat();
  n = LookUpLabels(ViewOf(src, rig, true), to, {}, &out);
  ASSERT_TRUE(n.ok());
  EXPECT_GT(*n, 10000);
  // Without colour only depth separates labels: where the box stands on the
  // floor both have the same depth, and the nearest source pixel may be
  // across the contact line (half a pixel at most).
  EXPECT_LE(Score(out, dst).wrong, *n / 1000);
}

// The APC's registered depth keeps about one pixel in every 2x2: a source
// with such holes still transfers (nearly) what the dense one does.
TEST(LabelLookupTest, SparseSourceDepthStillTransfers) {
  const Rig rig = TestRig();
  const RigFrame src =
      RenderFrame(kRoom, rig, LookAt({0, 0, 1.2}, {3, 0, 0.5}), 0);
  const RigFrame dst =
      RenderFrame(kRoom, rig, LookAt({0.2, 0.3, 1.2}, {3, 0.3, 0.5}), 1);
  LookupView from = ViewOf(src, rig, true);
  cv::Mat out;
  StatusOr<int64_t> dense =
      LookUpLabels(from, ViewOf(dst, rig, false), {}, &out);
  ASSERT_TRUE(dense.ok());
  from.depth_m = from.depth_m.clone();
  for (int r = 0; r < from.depth_m.rows; ++r) {
    for (int c = 0; c < from.depth_m.cols; ++c) {
      if (r % 2 != 0 || c % 2 != 0) from.depth_m.at<float>(r, c) = 0.0f;
    }
  }
  StatusOr<int64_t> sparse =
      LookUpLabels(from, ViewOf(dst, rig, false), {}, &out);
  ASSERT_TRUE(sparse.ok());
  EXPECT_GT(*dense, 10000);
  EXPECT_GE(*sparse, *dense * 95 / 100) << *sparse << " of " << *dense;
  EXPECT_LE(Score(out, dst).wrong, *sparse / 200);
}

TEST(LabelLookupTest, BadInputsAreNamed) {
  const Rig rig = TestRig();
  const RigFrame f =
      RenderFrame(kRoom, rig, LookAt({0, 0, 1.2}, {3, 0, 0.5}), 0);
  cv::Mat out;
  LookupView src = ViewOf(f, rig, true);
  src.labels = cv::Mat(10, 10, CV_32SC1, cv::Scalar(1));
  StatusOr<int64_t> n = LookUpLabels(src, ViewOf(f, rig, false), {}, &out);
  ASSERT_FALSE(n.ok());
  EXPECT_NE(n.status().message().find("source labels"), std::string::npos)
      << n.status();
  LookupView dst = ViewOf(f, rig, false);
  dst.depth_m = cv::Mat(10, 10, CV_32FC1, cv::Scalar(1));
  n = LookUpLabels(ViewOf(f, rig, true), dst, {}, &out);
  ASSERT_FALSE(n.ok());
  EXPECT_NE(n.status().message().find("target"), std::string::npos)
      << n.status();
}

}  // namespace
}  // namespace rir::annotation
