#include "plugins/sfm/pipeline/bundle_adjustment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "plugins/sfm/testing/synthetic_scene.h"

namespace rir::sfm {
namespace {

using testing::PaperRig;
using testing::RandomPerturbation;
using testing::RoomLandmarks;
using testing::RotateAndMovePath;
using testing::SceneOptions;
using testing::SimulateMatches;

double TranslationErrorM(const Rigid3d& a, const Rigid3d& b) {
  return (a.translation - b.translation).norm();
}

struct PlanarScene {
  Rig rig = PaperRig();
  std::vector<Rigid3d> truth_poses = RotateAndMovePath(2, 8);
  std::vector<PointMatch> matches;
  BundleState initial;
};

// The rig scene with perturbed extrinsics and poses. Camera 0 keeps its true
// position and heading (the gauge BA holds) but gets a wrong tilt, which the
// planar motion makes observable.
PlanarScene MakePerturbedScene(double outlier_fraction, uint32_t seed) {
  PlanarScene s;
  std::mt19937 rng(seed);
  SceneOptions options;
  options.outlier_fraction = outlier_fraction;
  const auto landmarks = RoomLandmarks(options, &rng);
  s.matches = SimulateMatches(s.rig, s.truth_poses, landmarks, options, &rng);
  for (size_t c = 0; c < s.rig.cameras.size(); ++c) {
    const Rigid3d& truth = s.rig.cameras[c].base_from_camera;
    if (c == 0) {
      // 1 deg of extra tilt about the camera's own x axis (right).
      s.initial.base_from_camera.push_back(
          truth * Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(
                              M_PI / 180, Eigen::Vector3d::UnitX())),
                          Eigen::Vector3d::Zero()));
    } else {
      s.initial.base_from_camera.push_back(truth *
                                           RandomPerturbation(1.5, 0.02, &rng));
    }
  }
  for (size_t f = 0; f < s.truth_poses.size(); ++f) {
    const Rigid3d& truth = s.truth_poses[f];
    if (f == 0) {
      s.initial.world_from_base.push_back(truth);
      continue;
    }
    std::normal_distribution<double> n(0.0, 1.0);
    const Pose2d noisy{truth.translation.x() + 0.01 * n(rng),
                       truth.translation.y() + 0.01 * n(rng),
                       YawOf(truth.rotation) + 0.01 * n(rng)};
    s.initial.world_from_base.push_back(noisy.ToRigid3d(0.0));
  }
  return s;
}

void ExpectRecovered(const PlanarScene& s, const BundleState& state) {
  for (size_t c = 0; c < s.rig.cameras.size(); ++c) {
    const Rigid3d& truth = s.rig.cameras[c].base_from_camera;
    EXPECT_LT(RotationDistanceDeg(state.base_from_camera[c], truth), 0.03)
        << "camera " << c;
    EXPECT_LT(TranslationErrorM(state.base_from_camera[c], truth), 0.001)
        << "camera " << c;
  }
  for (size_t f = 0; f < s.truth_poses.size(); ++f) {
    EXPECT_LT(TranslationErrorM(state.world_from_base[f], s.truth_poses[f]),
              0.001)
        << "frame " << f;
    EXPECT_LT(RotationDistanceDeg(state.world_from_base[f], s.truth_poses[f]),
              0.03)
        << "frame " << f;
  }
}

TEST(BundleAdjustmentTest, DefaultOptionsAreValid) {
  EXPECT_TRUE(BundleOptions().Check().ok());
}

TEST(BundleAdjustmentTest, PlanarRecoversPerturbedExtrinsics) {
  PlanarScene s = MakePerturbedScene(0.0, 11);
  ASSERT_GT(s.matches.size(), 1000u);
  // The perturbation is real: camera 1 starts more than 1 deg off.
  ASSERT_GT(RotationDistanceDeg(s.initial.base_from_camera[1],
                                s.rig.cameras[1].base_from_camera),
            1.0);
  BundleState state = s.initial;
  BundleOptions options;
  StatusOr<BundleSummary> summary = BundleAdjust(options, s.matches, &state);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_LT(summary->final_cost, summary->initial_cost);
  EXPECT_EQ(summary->termination, "CONVERGENCE") << summary->brief;
  EXPECT_LT(summary->inlier_rmse_m, 0.003);
  ExpectRecovered(s, state);
}

TEST(BundleAdjustmentTest, RobustLossToleratesOutliers) {
  PlanarScene s = MakePerturbedScene(0.2, 12);
  BundleState state = s.initial;
  BundleOptions options;
  options.loss = "cauchy";
  options.loss_scale_m = 0.01;
  StatusOr<BundleSummary> summary = BundleAdjust(options, s.matches, &state);
  ASSERT_TRUE(summary.ok()) << summary.status();
  ExpectRecovered(s, state);
}

TEST(BundleAdjustmentTest, FixedExtrinsicsCannotExplainTheData) {
  // With extrinsics held at the wrong nominal values the residual stays
  // large: the extrinsics are really variables in the default setting.
  PlanarScene s = MakePerturbedScene(0.0, 13);
  BundleState fixed_state = s.initial, free_state = s.initial;
  BundleOptions options;
  options.optimize_extrinsics = false;
  auto fixed = BundleAdjust(options, s.matches, &fixed_state);
  auto free = BundleAdjust(BundleOptions(), s.matches, &free_state);
  ASSERT_TRUE(fixed.ok() && free.ok());
  EXPECT_GT(fixed->inlier_rmse_m, 3 * free->inlier_rmse_m);
  for (size_t c = 0; c < s.rig.cameras.size(); ++c) {
    EXPECT_TRUE(fixed_state.base_from_camera[c].ToMatrix().isApprox(
        s.initial.base_from_camera[c].ToMatrix(), 1e-12));
  }
}

TEST(BundleAdjustmentTest, BaseHeightIsExactlyConstant) {
  PlanarScene s = MakePerturbedScene(0.0, 14);
  BundleState state = s.initial;
  // Start every pose off the plane: tilted and at the wrong height. The
  // planar model has no height variable, so the output must be exact.
  for (size_t f = 0; f < state.world_from_base.size(); ++f) {
    state.world_from_base[f] =
        state.world_from_base[f] *
        Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(
                    0.05, Eigen::Vector3d(1, 1, 0).normalized())),
                Eigen::Vector3d(0, 0, 0.3));
  }
  // Plus one frame no match touches.
  state.world_from_base.push_back(Pose2d{5, 5, 1}.ToRigid3d(0.7));
  BundleOptions options;
  options.base_height_m = 0.0;
  auto summary = BundleAdjust(options, s.matches, &state);
  ASSERT_TRUE(summary.ok()) << summary.status();
  for (size_t f = 0; f < state.world_from_base.size(); ++f) {
    const Rigid3d& pose = state.world_from_base[f];
    EXPECT_EQ(pose.translation.z(), 0.0) << "frame " << f;
    EXPECT_EQ(pose.rotation.x(), 0.0) << "frame " << f;
    EXPECT_EQ(pose.rotation.y(), 0.0) << "frame " << f;
  }
}

TEST(BundleAdjustmentTest, FreeModeRecoversSixDofTrajectory) {
  // A hand-held camera: 6-DoF wobbly path in the room, identity extrinsics.
  Rig rig;
  rig.cameras.push_back(Camera());
  std::vector<Rigid3d> truth;
  for (int f = 0; f < 20; ++f) {
    const double t = f * 0.1;
    const Eigen::Quaterniond q(
        Eigen::AngleAxisd(0.3 * t, Eigen::Vector3d::UnitY()) *
        Eigen::AngleAxisd(0.1 * std::sin(t), Eigen::Vector3d::UnitX()));
    truth.emplace_back(
        q, Eigen::Vector3d(0.2 * t, 0.05 * std::sin(3 * t), -0.1 * t));
  }
  std::mt19937 rng(5);
  SceneOptions scene;
  scene.matches_per_pair = 30;
  const auto landmarks = RoomLandmarks(scene, &rng);
  const auto matches = SimulateMatches(rig, truth, landmarks, scene, &rng);
  ASSERT_GT(matches.size(), 500u);
  BundleState state;
  state.base_from_camera = {Rigid3d()};
  for (size_t f = 0; f < truth.size(); ++f) {
    state.world_from_base.push_back(
        f == 0 ? truth[0] : truth[f] * RandomPerturbation(1.0, 0.02, &rng));
  }
  BundleOptions options;
  options.planar = false;
  auto summary = BundleAdjust(options, matches, &state);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->num_variable_frames, 19);
  for (size_t f = 0; f < truth.size(); ++f) {
    // 1 mm point noise, 20 frames: millimetre-level drift is the noise floor;
    // the start was 20 mm / 1 deg off.
    EXPECT_LT(TranslationErrorM(state.world_from_base[f], truth[f]), 0.002);
    EXPECT_LT(RotationDistanceDeg(state.world_from_base[f], truth[f]), 0.05);
  }
  EXPECT_TRUE(state.base_from_camera[0].ToMatrix().isIdentity(1e-12));
}

// The anisotropic noise model: depth noise along the viewing ray, pixel
// noise across it, and a whitening whose squared norm is the Mahalanobis
// distance (scaled by the reference sigma).
TEST(BundleAdjustmentTest, WhiteningIsTheMahalanobisDistance) {
  const Eigen::Vector3d p(0.4, -0.3, 2.5);
  const Eigen::Matrix3d s = LiftedPointCovariance(p, 500.0, 1.0);
  const Eigen::Vector3d u = p.normalized();
  const Eigen::Vector3d across = u.cross(Eigen::Vector3d::UnitX()).normalized();
  const double axial = DepthSigmaM(2.5) * p.norm() / 2.5;
  EXPECT_NEAR(u.dot(s * u), axial * axial, 1e-12);
  EXPECT_NEAR(across.dot(s * across), std::pow(p.norm() / 500.0, 2), 1e-12);
  // Far points are noisier along the ray than across it.
  EXPECT_GT(axial, 1.5 * p.norm() / 500.0);

  std::mt19937 rng(3);
  const Rigid3d rot = RandomPerturbation(30, 0, &rng);
  const Eigen::Matrix3d r = rot.rotation.toRotationMatrix();
  const Eigen::Matrix3d sb =
      LiftedPointCovariance(Eigen::Vector3d(-0.2, 0.1, 1.2), 500.0, 1.0);
  const Eigen::Matrix3d w = MatchWhitening(s, sb, r, 0.0025);
  const Eigen::Matrix3d info = (s + r * sb * r.transpose()).inverse();
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d::Random() * 0.01;
    EXPECT_NEAR((w * d).squaredNorm(), 0.0025 * 0.0025 * d.dot(info * d),
                1e-12);
  }
}

TEST(BundleAdjustmentTest, BadInputIsAClearError) {
  BundleState state;
  state.world_from_base.resize(2);
  state.base_from_camera.resize(1);
  PointMatch m;
  m.frame_b = 5;
  auto out = BundleAdjust(BundleOptions(), {m}, &state);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(out.status().message().find("match 0"), std::string::npos);

  m.frame_b = 0;  // same observation on both sides
  out = BundleAdjust(BundleOptions(), {m}, &state);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.status().message().find("same observation"), std::string::npos);

  BundleOptions bad;
  bad.loss_scale_m = -1;
  out = BundleAdjust(bad, {}, &state);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.status().message().find("loss_scale_m"), std::string::npos);
}

}  // namespace
}  // namespace rir::sfm
