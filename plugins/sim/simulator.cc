#include "plugins/sim/simulator.h"

#include <boost/asio/post.hpp>
#include <boost/asio/thread_pool.hpp>
#include <algorithm>
#include <future>

namespace rir::sim {

Simulator::~Simulator() {
  if (pool_) pool_->join();
}

StatusOr<std::unique_ptr<Simulator>> Simulator::Create(
    const Place& place, const SimOptions& options) {
  if (options.stride < 1) {
    return InvalidArgumentError(
        "Invalid SimOptions. stride = " + std::to_string(options.stride) +
        ". Violated constraint: stride >= 1");
  }
  if (options.threads < 1) {
    return InvalidArgumentError(
        "Invalid SimOptions. threads = " + std::to_string(options.threads) +
        ". Violated constraint: threads >= 1");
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
  sim->lighting_.ambient = sim->scene_.ambient;
  if (options.phase == Phase::kTest) {
    const Eigen::Vector3d& t = place.test.light_tint;
    sim->lighting_.gain = static_cast<float>(place.test.light_gain);
    sim->lighting_.tint_bgr = cv::Vec3f(t.z(), t.y(), t.x());
    // The camera's auto exposure aims at another brightness (a setting
    // changed, or a camera of another make).
    sim->options_.sensor.exposure_target =
        std::min(0.95, sim->options_.sensor.exposure_target *
                           place.test.exposure_bias);
  }
  if (options.threads > 1) {
    sim->pool_ =
        std::make_unique<boost::asio::thread_pool>(options.threads - 1);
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

StatusOr<RigFrame> Simulator::RenderFrame(
    int64_t tick, std::vector<cv::Mat>* category_maps) const {
  if (tick < 0 || tick >= NumFrames()) {
    return OutOfRangeError("frame " + std::to_string(tick) +
                           " is outside [0, " + std::to_string(NumFrames()) +
                           ")");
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
    // Scratch images are reused per thread; the instance map (and the
    // category map when asked for) leave with the frame, so they get fresh
    // buffers instead of being overwritten by the next render.
    thread_local RenderOutput ideal;
    ideal.instance.release();
    if (category_maps != nullptr) ideal.category.release();
    Render(scene_, cam, world_from_camera, lighting_, &ideal);
    const uint64_t noise_seed =
        (static_cast<uint64_t>(options_.seed) << 40) ^
        (static_cast<uint64_t>(tick * options_.stride) << 4) ^ (c << 1) ^
        (options_.phase == Phase::kTest ? 1u : 0u);
    RgbdImage& img = frame.images[c];
    img.camera_index = static_cast<int>(c);
    ApplySensor(options_.sensor, cam, noise_seed, ideal, &img.color,
                &img.depth);
    frame.world_from_camera[c] = world_from_camera;
    frame.labels[c] = LabelMap{ideal.instance};
    categories[c] = ideal.category;
  };
  if (pool_ != nullptr && n > 1) {
    // Camera c runs on lane c % threads; lane 0 is this thread, so workers
    // keep their per-thread scratch buffers from frame to frame.
    const size_t lanes = std::min<size_t>(options_.threads, n);
    std::vector<std::future<void>> done;
    for (size_t lane = 1; lane < lanes; ++lane) {
      auto task = std::make_shared<std::packaged_task<void()>>([&, lane] {
        for (size_t c = lane; c < n; c += lanes) render_camera(c);
      });
      done.push_back(task->get_future());
      boost::asio::post(*pool_, [task] { (*task)(); });
    }
    for (size_t c = 0; c < n; c += lanes) render_camera(c);
    for (auto& f : done) f.get();
  } else {
    for (size_t c = 0; c < n; ++c) render_camera(c);
  }
  if (category_maps != nullptr) *category_maps = std::move(categories);
  return frame;
}

}  // namespace rir::sim
