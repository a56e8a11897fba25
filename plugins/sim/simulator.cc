#include "plugins/sim/simulator.h"

#include <thread>

namespace rir::sim {

StatusOr<std::unique_ptr<Simulator>> Simulator::Create(const Place& place,
                                                       const SimOptions& options) {
  if (options.stride < 1) {
    return InvalidArgumentError("stride = " + std::to_string(options.stride) +
                                " violates stride >= 1");
  }
  std::unique_ptr<Simulator> sim(new Simulator());
  sim->place_ = place;
  sim->options_ = options;
  RIR_ASSIGN_OR_RETURN(sim->scene_, BuildScene(place, options.phase));
  const FreeSpace free(place, sim->scene_.objects, place.scan.clearance_m);
  if (options.phase == Phase::kTrain) {
    RIR_ASSIGN_OR_RETURN(sim->path_, TrainingPath(place, free));
  } else {
    RIR_ASSIGN_OR_RETURN(sim->path_, TestPath(place, free, place.seed));
  }
  sim->nominal_rig_ = NominalRig(options.rig);
  sim->true_rig_ = TrueRig(options.rig, options.seed);
  if (options.phase == Phase::kTest) {
    const Eigen::Vector3d& t = place.test.light_tint;
    sim->lighting_.gain = static_cast<float>(place.test.light_gain);
    sim->lighting_.tint_bgr = cv::Vec3f(t.z(), t.y(), t.x());
  }
  return sim;
}

int64_t Simulator::NumFrames() const {
  const int64_t n = static_cast<int64_t>(path_.frames.size());
  return (n + options_.stride - 1) / options_.stride;
}

Rigid3d Simulator::WorldFromBase(int64_t tick) const {
  return path_.frames[tick * options_.stride].ToRigid3d(0.0);
}

double Simulator::Timestamp(int64_t tick) const {
  return path_.timestamps_s[tick * options_.stride];
}

StatusOr<RigFrame> Simulator::RenderFrame(int64_t tick,
                                          std::vector<cv::Mat>* category_maps) const {
  if (tick < 0 || tick >= NumFrames()) {
    return OutOfRangeError("frame " + std::to_string(tick) + " is outside [0, " +
                           std::to_string(NumFrames()) + ")");
  }
  RigFrame frame;
  frame.tick = tick;
  frame.timestamp_s = Timestamp(tick);
  const Rigid3d world_from_base = WorldFromBase(tick);
  frame.world_from_base = world_from_base;
  const size_t n = true_rig_.cameras.size();
  frame.images.resize(n);
  frame.world_from_camera.resize(n);
  frame.labels.resize(n);
  std::vector<cv::Mat> categories(n);
  auto render_camera = [&](size_t c) {
    const Camera& cam = true_rig_.cameras[c];
    const Rigid3d world_from_camera = world_from_base * cam.base_from_camera;
    RenderOutput ideal;
    Render(scene_, cam, world_from_camera, lighting_, &ideal);
    const uint64_t noise_seed =
        (static_cast<uint64_t>(options_.seed) << 40) ^
        (static_cast<uint64_t>(tick * options_.stride) << 4) ^ (c << 1) ^
        (options_.phase == Phase::kTest ? 1u : 0u);
    RgbdImage& img = frame.images[c];
    img.camera_index = static_cast<int>(c);
    ApplySensor(options_.sensor, cam, noise_seed, ideal, &img.color, &img.depth);
    frame.world_from_camera[c] = world_from_camera;
    frame.labels[c] = LabelMap{ideal.instance};
    categories[c] = ideal.category;
  };
  if (options_.threads > 1) {
    std::vector<std::thread> pool;
    const size_t workers = std::min<size_t>(options_.threads, n);
    for (size_t w = 0; w < workers; ++w) {
      pool.emplace_back([&, w] {
        for (size_t c = w; c < n; c += workers) render_camera(c);
      });
    }
    for (auto& t : pool) t.join();
  } else {
    for (size_t c = 0; c < n; ++c) render_camera(c);
  }
  if (category_maps != nullptr) *category_maps = std::move(categories);
  return frame;
}

}  // namespace rir::sim
