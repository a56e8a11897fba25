// Sequential consensus and path lengths (pair_checks.h) on pair records
// built from known base poses: true pairs carry the exact relative
// transform, a false one is a 0.30 m slide of it.
#include "plugins/sfm/pipeline/pair_checks.h"

#include <gtest/gtest.h>

namespace rir::sfm {
namespace {

Rig TwoCameraRig() {
  Rig rig;
  for (int c = 0; c < 2; ++c) {
    Camera cam;
    cam.name = "cam" + std::to_string(c);
    cam.base_from_camera =
        Pose2d{0.05 * c, 0.0, c * 1.5707963267948966}.ToRigid3d(1.3);
    rig.cameras.push_back(cam);
  }
  return rig;
}

// The base moves 0.30 m along x and turns 0.5 rad per frame.
Rigid3d WorldFromBase(int frame) {
  return Pose2d{0.3 * frame, 0.0, 0.5 * frame}.ToRigid3d(0.0);
}

PairRecord TruePair(const Rig& rig, int fa, int ca, int fb, int cb,
                    bool loop = false, int inliers = 50) {
  PairRecord r{fa, ca, fb, cb, loop, true, inliers, 0.001, 0, ""};
  r.aligned = true;
  r.a_from_b =
      (WorldFromBase(fa) * rig.cameras[ca].base_from_camera).Inverse() *
      WorldFromBase(fb) * rig.cameras[cb].base_from_camera;
  return r;
}

// The same pair, but as if frame b stood 0.30 m further along world x.
PairRecord SlidPair(const Rig& rig, int fa, int ca, int fb, int cb,
                    bool loop = false, int inliers = 300) {
  PairRecord r = TruePair(rig, fa, ca, fb, cb, loop, inliers);
  const Rigid3d slid =
      Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.3, 0, 0)) *
      WorldFromBase(fb);
  r.a_from_b =
      (WorldFromBase(fa) * rig.cameras[ca].base_from_camera).Inverse() * slid *
      rig.cameras[cb].base_from_camera;
  return r;
}

std::vector<PairRecord*> Pointers(std::vector<PairRecord>& pairs) {
  std::vector<PairRecord*> out;
  for (PairRecord& p : pairs) out.push_back(&p);
  return out;
}

TEST(PairChecksTest, PredictorInvertsItself) {
  const Rig rig = TwoCameraRig();
  const BasePredictor predict{rig, true, 0.0};
  const PairRecord r = TruePair(rig, 2, 0, 3, 1);
  const Rigid3d b = predict.BaseB(r, WorldFromBase(2));
  EXPECT_LT((b.translation - WorldFromBase(3).translation).norm(), 1e-9);
  const Rigid3d a = predict.BaseA(r, WorldFromBase(3));
  EXPECT_LT((a.translation - WorldFromBase(2).translation).norm(), 1e-9);
  EXPECT_LT(RotationDistanceDeg(a, WorldFromBase(2)), 1e-6);
}

TEST(PairChecksTest, ConsensusDropsTheSlideAgainstTwoAgreeingPairs) {
  const Rig rig = TwoCameraRig();
  std::vector<PairRecord> pairs = {
      TruePair(rig, 0, 0, 1, 0), TruePair(rig, 0, 1, 1, 1),
      TruePair(rig, 0, 0, 1, 1),
      // The slide has the most inliers, but it is alone.
      SlidPair(rig, 0, 1, 1, 0)};
  const int dropped = RejectDisagreeingSequential({rig, true, 0.0}, 2, 0.2,
                                                  10.0, Pointers(pairs));
  EXPECT_EQ(dropped, 1);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(pairs[i].accepted) << i;
  EXPECT_FALSE(pairs[3].accepted);
  EXPECT_EQ(pairs[3].rejected_by, PairStage::kSequentialConsensus);
  EXPECT_NE(pairs[3].failure.find("disagrees with 3"), std::string::npos)
      << pairs[3].failure;
}

TEST(PairChecksTest, ConsensusLeavesOneAgainstOneAndCanBeDisabled) {
  const Rig rig = TwoCameraRig();
  std::vector<PairRecord> pairs = {TruePair(rig, 0, 0, 1, 0),
                                   SlidPair(rig, 0, 1, 1, 0)};
  EXPECT_EQ(RejectDisagreeingSequential({rig, true, 0.0}, 2, 0.2, 10.0,
                                        Pointers(pairs)),
            0);
  pairs.push_back(TruePair(rig, 0, 1, 1, 1));
  EXPECT_EQ(RejectDisagreeingSequential({rig, true, 0.0}, 2, 0.0, 10.0,
                                        Pointers(pairs)),
            0);
  for (const PairRecord& p : pairs) EXPECT_TRUE(p.accepted);
}

TEST(PairChecksTest, PathLengthsSkipUnplacedFrames) {
  std::vector<std::optional<Rigid3d>> placed;
  for (int n = 0; n < 6; ++n) placed.push_back(WorldFromBase(n));
  placed[0].reset();  // nothing travelled before the first placed frame
  placed[3].reset();  // carries frame 2's value; frame 4 counts from 2
  const std::vector<double> path = PathLengthsM(placed);
  ASSERT_EQ(path.size(), 6u);
  EXPECT_DOUBLE_EQ(path[0], 0.0);
  EXPECT_DOUBLE_EQ(path[1], 0.0);
  EXPECT_NEAR(path[2], 0.3, 1e-12);
  EXPECT_NEAR(path[3], 0.3, 1e-12);
  EXPECT_NEAR(path[4], 0.9, 1e-12);
  EXPECT_NEAR(path[5], 1.2, 1e-12);
}

}  // namespace
}  // namespace rir::sfm
