#pragma once
// Pipeline-level checks of aligned pairs against each other and against the
// chained poses (the per-pair dense checks are in depth_check.h). Both drop
// a pair by setting `accepted = false` and a `failure` that says why.

#include <optional>
#include <vector>

#include "engine/vision/types.h"
#include "plugins/sfm/pipeline/panoramic_sfm.h"

namespace rir::sfm {

// How a pair moves the base: world_from_base_b predicted from frame a's
// pose through the pair's a_from_b and the rig, projected onto the plane
// (x, y, yaw at height_m) when planar.
struct BasePredictor {
  const Rig& rig;
  bool planar = true;
  double height_m = 0.0;

  Rigid3d BaseB(const PairRecord& r, const Rigid3d& world_from_base_a) const;
  // The inverse direction: world_from_base_a from frame b's pose.
  Rigid3d BaseA(const PairRecord& r, const Rigid3d& world_from_base_b) const;
  // The pair's base motion base_a_from_base_b through the nominal rig (not
  // projected): what the pose graph measures.
  Rigid3d Relative(const PairRecord& r) const;
};

// Places unplaced frames (nullopt in `world_from_base`) through accepted
// pairs, in either direction, to placed ones: per frame the pair with most
// inliers, sweeping until nothing changes. Placed frames are left alone;
// returns the number placed.
int PlaceFramesByPairs(const BasePredictor& predict,
                       const std::vector<PairRecord*>& pairs,
                       std::vector<std::optional<Rigid3d>>* world_from_base);

// Sequential consensus. Each frame has several sequential pairs (every
// camera to the previous frames, same camera and neighbours), and each
// predicts the frame's base pose from the already chained frames. A false
// pair (a slide along a periodic texture, a twin) predicts a pose far from
// the others; when a group of at least two pairs agrees within tolerance_m
// and tolerance_deg (the largest group wins, then the one with most
// inliers), the accepted sequential pairs outside it are dropped. A
// disagreement of one pair against one is left to the adjustment. `pairs`
// are all pairs of the run (loops and rejected ones are skipped); returns
// the number dropped. tolerance_m <= 0 disables it.
int RejectDisagreeingSequential(const BasePredictor& predict, int num_frames,
                                double tolerance_m, double tolerance_deg,
                                const std::vector<PairRecord*>& pairs);

// Distance travelled up to each frame along the placed frames' positions
// (unplaced frames carry the last value).
std::vector<double> PathLengthsM(
    const std::vector<std::optional<Rigid3d>>& world_from_base);

}  // namespace rir::sfm
