#pragma once
// Simulator: one place, one phase — the scene, the true and nominal rig,
// the scan path, and RigFrames rendered on demand with full ground truth.
//
//   RIR_ASSIGN_OR_RETURN(Place place, LoadPlace(path));
//   SimOptions opt;  opt.phase = Phase::kTest;  opt.seed = 7;
//   RIR_ASSIGN_OR_RETURN(auto sim, Simulator::Create(place, opt));
//   for (int64_t t = 0; t < sim->NumFrames(); ++t) {
//     RIR_ASSIGN_OR_RETURN(RigFrame f, sim->RenderFrame(t));
//   }
//
// The base frame sits on the floor (z = 0) under the rig; world_from_base is
// Pose2d::ToRigid3d(0). Frames are rendered with the TRUE rig; RenderFrame
// is const and thread-safe. The seed decides the rig perturbation and the
// sensor noise; the paths depend on the place only.

#include <memory>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"
#include "plugins/sim/path.h"
#include "plugins/sim/place.h"
#include "plugins/sim/rasterizer.h"
#include "plugins/sim/rig_model.h"
#include "plugins/sim/scene.h"
#include "plugins/sim/sensor_model.h"

namespace boost::asio {
class thread_pool;
}

namespace rir::sim {

struct SimOptions {
  Phase phase = Phase::kTrain;
  uint32_t seed = 1;
  int stride = 1;        // keep every stride-th frame of the path
  RigOptions rig;        // resolution, perturbation
  SensorOptions sensor;  // SensorOptions::Ideal() for exact geometry
  // Cameras of one frame rendered in parallel (>= 1): RenderFrame runs one
  // camera itself and the others on a pool of threads - 1 workers that
  // lives as long as the Simulator. Output does not depend on it.
  int threads = 1;
};

class Simulator {
 public:
  ~Simulator();
  static StatusOr<std::unique_ptr<Simulator>> Create(const Place& place,
                                                     const SimOptions& options);

  int64_t NumFrames() const;
  // Frame `tick` (0-based, after the stride). `category_maps`, when given,
  // receives one CV_32S category-id map per camera.
  StatusOr<RigFrame> RenderFrame(
      int64_t tick, std::vector<cv::Mat>* category_maps = nullptr) const;
  // world_from_base of frame `tick` without rendering.
  Rigid3d WorldFromBase(int64_t tick) const;
  double Timestamp(int64_t tick) const;

  const Place& place() const { return place_; }
  const SimOptions& options() const { return options_; }
  const Scene& scene() const { return scene_; }
  const ScanPath& path() const { return path_; }
  const Rig& nominal_rig() const { return nominal_rig_; }
  const Rig& true_rig() const { return true_rig_; }
  const Lighting& lighting() const { return lighting_; }

 private:
  Simulator() = default;
  Place place_;
  SimOptions options_;
  Scene scene_;
  ScanPath path_;
  Rig nominal_rig_, true_rig_;
  Lighting lighting_;
  std::unique_ptr<boost::asio::thread_pool> pool_;  // threads - 1 workers
};

}  // namespace rir::sim
