#pragma once
// Where the robot can drive, and the two scan paths (paper §4.2).
//
// Training: rotate-and-move. Stops lie on a lattice of `move_step_m`
// (0.3 m) over the free floor; the robot visits every reachable stop,
// moving between lattice neighbours only (each move exactly 0.3 m; moves
// through already-visited stops carry no frames), and at each new stop
// turns `turn_deg` (two full circles) taking a frame every angle step
// (720° / round(720° / angle_step_deg), so the turns close exactly).
// Test: a smooth path through free space along seeded waypoints that are
// off the training lattice, sampled every `test_step_m`, the robot's yaw
// swinging around its heading so the cameras look around.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"
#include "plugins/sim/place.h"
#include "plugins/sim/scene.h"

namespace rir::sim {

// Free floor at 5 cm: inside a room, and at least `clearance_m` from walls
// (outside openings) and from every object part lower than the rig.
class FreeSpace {
 public:
  FreeSpace(const Place& place, const std::vector<PlacedObject>& objects,
            double clearance_m);
  bool Free(const Eigen::Vector2d& p_m) const;
  // Every point of the segment is free (checked every 2.5 cm).
  bool SegmentFree(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  double resolution_m() const { return res_; }
  int width() const { return w_; }
  int height() const { return h_; }
  Eigen::Vector2d CellCenter(int ix, int iy) const;
  bool CellFree(int ix, int iy) const;
  double FreeAreaM2() const;

 private:
  double res_ = 0.05;
  Eigen::Vector2d origin_;
  int w_ = 0, h_ = 0;
  std::vector<uint8_t> free_;
};

struct ScanPath {
  std::vector<Pose2d> frames;           // world_from_base per frame
  std::vector<double> timestamps_s;
  std::vector<int> stop_of_frame;       // training: stop index; test: -1
  std::vector<Eigen::Vector2d> stops;   // training stops in visit order
  // The full route: stops and pass-through lattice points, in order.
  std::vector<Eigen::Vector2d> route;
  double angle_step_deg = 0;            // training: the step actually used
};

// Fails when no lattice point near the start is free.
StatusOr<ScanPath> TrainingPath(const Place& place, const FreeSpace& free);
StatusOr<ScanPath> TestPath(const Place& place, const FreeSpace& free,
                            uint32_t seed);

}  // namespace rir::sim
