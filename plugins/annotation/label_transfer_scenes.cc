#include "plugins/annotation/label_transfer_scenes.h"

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "engine/vision/io/dataset.h"
#include "plugins/annotation/test_scene.h"

namespace rir::annotation {
namespace {

std::string SizeName(const Camera& c) {
  return std::to_string(c.width) + "x" + std::to_string(c.height);
}

// A 6 x 5 m room, 2.6 m high, with furniture: large slanted surfaces (floor
// and walls seen obliquely, where the splat's footprints overlap) and
// occluding edges, like the simulator's places.
std::vector<testing::Box> Room() {
  using testing::Box;
  return {Box{{-3.0, -2.5, -0.05}, {3.0, 2.5, 0.0}, 1, {70, 90, 110}},
          Box{{3.0, -2.5, 0.0}, {3.1, 2.5, 2.6}, 2, {200, 200, 190}},
          Box{{-3.0, 2.5, 0.0}, {3.0, 2.6, 2.6}, 3, {190, 200, 200}},
          Box{{-3.0, -2.6, 0.0}, {3.0, -2.5, 2.6}, 4, {180, 190, 210}},
          Box{{1.0, -0.6, 0.0}, {1.8, 0.6, 0.75}, 5, {40, 80, 140}},
          Box{{2.6, 0.8, 0.0}, {3.0, 2.2, 1.9}, 6, {30, 60, 90}},
          Box{{1.2, -0.3, 0.75}, {1.5, 0.0, 0.95}, 7, {20, 160, 220}},
          Box{{-0.5, 1.6, 0.0}, {0.3, 2.5, 0.45}, 8, {120, 40, 60}}};
}

TransferPair RoomPair(int width, int height) {
  Camera cam;
  cam.name = "cam0";
  cam.width = width;
  cam.height = height;
  cam.fx = cam.fy = 570.3 * width / 640.0;
  cam.cx = (width - 1) / 2.0;
  cam.cy = (height - 1) / 2.0;
  cam.depth_min_m = 0.3;
  cam.depth_max_m = 8.0;
  Rig rig;
  rig.cameras.push_back(cam);
  TransferPair pair;
  pair.name = "room/" + SizeName(cam);
  pair.source_camera = pair.target_camera = cam;
  pair.world_from_source = testing::LookAt({-1.5, -0.6, 1.4}, {1.5, 0.4, 0.6});
  pair.world_from_target = testing::LookAt({-1.2, -0.95, 1.4}, {1.5, 0.0, 0.7});
  const std::vector<testing::Box> room = Room();
  RigFrame s = testing::RenderFrame(room, rig, pair.world_from_source, 0);
  RigFrame t = testing::RenderFrame(room, rig, pair.world_from_target, 1);
  pair.source = s.images[0];
  pair.source_labels = s.labels[0]->ids;
  pair.target = t.images[0];
  return pair;
}

// Camera `camera` of frames `from` -> `to` of a dataset, ground truth.
Status DatasetPair(const std::string& path, const std::string& scene,
                   int64_t from, int64_t to, TransferPair* pair) {
  RIR_ASSIGN_OR_RETURN(std::unique_ptr<DatasetReader> reader,
                       OpenDataset(path, {}));
  if (reader->num_frames() <= to) {
    return OutOfRangeError(path + ": needs " + std::to_string(to + 1) +
                           " frames");
  }
  RIR_ASSIGN_OR_RETURN(RigFrame s, reader->ReadFrame(from));
  RIR_ASSIGN_OR_RETURN(RigFrame t, reader->ReadFrame(to));
  const Rig& rig = reader->rig();
  const std::optional<Rigid3d> ws = WorldFromCamera(s, rig, 0);
  const std::optional<Rigid3d> wt = WorldFromCamera(t, rig, 0);
  if (!ws || !wt || s.labels.empty() || !s.labels[0]) {
    return FailedPreconditionError(path + ": frames " + std::to_string(from) +
                                   ", " + std::to_string(to) +
                                   " need ground-truth poses and labels");
  }
  pair->source_camera = pair->target_camera = rig.cameras[0];
  pair->name = scene + "/" + SizeName(rig.cameras[0]);
  pair->world_from_source = *ws;
  pair->world_from_target = *wt;
  pair->source = s.images[0];
  pair->source_labels = s.labels[0]->ids;
  pair->target = t.images[0];
  return Status::Ok();
}

}  // namespace

LookupView TransferPair::Source() const {
  return LookupView{&source_camera, world_from_source, source.depth,
                    source.color, source_labels};
}

LookupView TransferPair::Target() const {
  return LookupView{&target_camera, world_from_target, target.depth,
                    target.color, cv::Mat()};
}

std::vector<TransferPair> TransferPairs(std::vector<std::string>* errors) {
  std::vector<TransferPair> pairs = {RoomPair(320, 240), RoomPair(640, 480)};
  auto add = [&](const std::string& path, const std::string& scene,
                 int64_t from, int64_t to) {
    TransferPair pair;
    const Status status = DatasetPair(path, scene, from, to, &pair);
    if (status.ok()) {
      pairs.push_back(std::move(pair));
    } else {
      errors->push_back("skipped " + scene + ": " + status.ToString());
    }
  };
  if (const char* data = std::getenv("RIR_DATA_DIR")) {
    add(std::string(data) + "/apc2016-shelf-scene0000/scene-0000", "apc", 0, 1);
  }
  if (const char* seqs = std::getenv("RIR_ANNOT_BENCH_SEQS")) {
    std::istringstream list(seqs);
    std::string path;
    while (std::getline(list, path, ',')) {
      if (path.empty()) continue;
      const std::string scene = std::filesystem::path(path).filename();
      add(path, scene + "-next", 30, 31);
      add(path, scene + "-3rd", 30, 33);
    }
  }
  return pairs;
}

}  // namespace rir::annotation
