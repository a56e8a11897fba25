// Reading PLACE/keyframes/ back (keyframes.h): keyframes.yaml by yaml-cpp,
// the rig sequence by rir's own reader (OpenRigSequence), so the folder is
// checked exactly as any rig sequence is.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <opencv2/core/utility.hpp>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/place/keyframes.h"

namespace rir {
namespace {

constexpr char kFormat[] = "rir.keyframes";
constexpr int kVersion = 1;

struct YamlEntry {
  int64_t tick = 0, training_tick = 0, labelled_images = 0;
};

StatusOr<std::vector<YamlEntry>> ParseSummary(const std::string& dir,
                                              KeyframeSummary* summary) {
  const std::string path = dir + "/keyframes.yaml";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return NotFoundError(path + ": missing (not a keyframe folder)");
  }
  RIR_ASSIGN_OR_RETURN(std::string text, ReadImageBytes(path));
  std::vector<YamlEntry> entries;
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap() || !root["format"] ||
        root["format"].as<std::string>() != kFormat) {
      return InvalidArgumentError(path + ": not a " + std::string(kFormat) +
                                  " file (no 'format: " + kFormat + "')");
    }
    const int version = root["version"] ? root["version"].as<int>() : -1;
    if (version != kVersion) {
      return InvalidArgumentError(path + ": format version " +
                                  std::to_string(version) + ", this build " +
                                  "reads version " + std::to_string(kVersion));
    }
    summary->made_by = root["made_by"] ? root["made_by"].as<std::string>() : "";
    if (const YAML::Node s = root["selection"]) {
      summary->voxel_size_m = s["voxel_size_m"].as<double>(0.0);
      summary->coverage_target = s["coverage_target"].as<double>(0.0);
      summary->coverage = s["coverage"].as<double>(0.0);
      summary->candidate_frames = s["candidate_frames"].as<int64_t>(0);
    }
    const YAML::Node list = root["keyframes"];
    if (!list || !list.IsSequence()) {
      return InvalidArgumentError(path + ": no 'keyframes' list");
    }
    for (size_t i = 0; i < list.size(); ++i) {
      YamlEntry e;
      e.tick = list[i]["tick"].as<int64_t>();
      e.training_tick = list[i]["training_tick"].as<int64_t>();
      e.labelled_images = list[i]["labelled_images"].as<int64_t>(0);
      if (e.tick != static_cast<int64_t>(i)) {
        return InvalidArgumentError(path + ": keyframe " + std::to_string(i) +
                                    " has tick " + std::to_string(e.tick));
      }
      summary->labelled_images += e.labelled_images;
      entries.push_back(e);
    }
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(path + ": " + e.what());
  }
  summary->keyframes = static_cast<int64_t>(entries.size());
  return entries;
}

}  // namespace

Rigid3d KeyframeSet::WorldFromCamera(size_t frame, size_t camera) const {
  return frames.at(frame).world_from_base *
         rig.cameras.at(camera).base_from_camera;
}

StatusOr<KeyframeSummary> ReadKeyframeSummary(const std::string& dir) {
  KeyframeSummary summary;
  RIR_ASSIGN_OR_RETURN(std::vector<YamlEntry> entries,
                       ParseSummary(dir, &summary));
  (void)entries;
  RIR_ASSIGN_OR_RETURN(Rig rig, ReadRigYaml(dir + "/rig.yaml"));
  summary.num_cameras = static_cast<int>(rig.cameras.size());
  if (!rig.cameras.empty()) {
    summary.width = rig.cameras[0].width;
    summary.height = rig.cameras[0].height;
  }
  summary.images = summary.keyframes * summary.num_cameras;
  return summary;
}

StatusOr<std::shared_ptr<const KeyframeImages>> KeyframeSet::Images(
    size_t frame) const {
  if (cache) return cache->Get(frame);
  if (frame >= frames.size()) {
    return OutOfRangeError(dir + ": keyframe " + std::to_string(frame) +
                           " of " + std::to_string(frames.size()));
  }
  // Not owning: the set holds the images (see keyframes.h).
  return std::shared_ptr<const KeyframeImages>(std::shared_ptr<void>(),
                                               &frames[frame].pixels);
}

StatusOr<KeyframeSet> LoadKeyframes(const std::string& dir,
                                    const KeyframeLoadOptions& options) {
  KeyframeSet set;
  set.dir = dir;
  RIR_ASSIGN_OR_RETURN(std::vector<YamlEntry> entries,
                       ParseSummary(dir, &set.summary));
  RIR_ASSIGN_OR_RETURN(std::unique_ptr<DatasetReader> opened,
                       OpenRigSequence(dir, DatasetOptions{}));
  std::shared_ptr<const DatasetReader> reader = std::move(opened);
  if (reader->num_frames() != static_cast<int64_t>(entries.size())) {
    return InvalidArgumentError(
        dir + "/frames.txt lists " + std::to_string(reader->num_frames()) +
        " frames, keyframes.yaml " + std::to_string(entries.size()));
  }
  set.rig = reader->rig();
  if (reader->instances()) set.instances = *reader->instances();
  set.summary.num_cameras = static_cast<int>(set.rig.cameras.size());
  if (!set.rig.cameras.empty()) {
    set.summary.width = set.rig.cameras[0].width;
    set.summary.height = set.rig.cameras[0].height;
  }
  for (int64_t i = 0; i < reader->num_frames(); ++i) {
    const std::optional<Rigid3d> pose = reader->world_from_base(i);
    if (!pose) {
      return InvalidArgumentError(dir + "/groundtruth.txt: no pose for " +
                                  "keyframe " + std::to_string(i));
    }
    Keyframe k;
    k.tick = i;
    k.training_tick = entries[static_cast<size_t>(i)].training_tick;
    k.timestamp_s = reader->timestamp_s(i);
    k.world_from_base = *pose;
    set.frames.push_back(std::move(k));
  }
  auto decode = [reader, prepare = options.prepare](
                    size_t i) -> StatusOr<KeyframeImages> {
    RIR_ASSIGN_OR_RETURN(RigFrame frame,
                         reader->ReadFrame(static_cast<int64_t>(i)));
    KeyframeImages k;
    k.images = std::move(frame.images);
    k.labels.resize(k.images.size());
    for (size_t c = 0; c < k.images.size() && c < frame.labels.size(); ++c) {
      if (frame.labels[c]) k.labels[c] = frame.labels[c]->ids;
    }
    if (prepare) prepare(&k);
    return k;
  };
  set.cache = std::make_shared<KeyframeImageCache>(set.frames.size(), decode,
                                                   options.cache_mb);
  // Every keyframe once, to fail here rather than mid-run and to count
  // the labelled images.
  const int n = static_cast<int>(set.frames.size());
  std::vector<Status> errors(set.frames.size());
  std::vector<int64_t> labelled(set.frames.size(), 0);
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      StatusOr<std::shared_ptr<const KeyframeImages>> k =
          set.cache->Get(static_cast<size_t>(i));
      if (!k.ok()) {
        errors[static_cast<size_t>(i)] = k.status();
        continue;
      }
      for (const cv::Mat& l : (*k)->labels) {
        labelled[static_cast<size_t>(i)] += !l.empty();
      }
    }
  });
  set.summary.labelled_images = 0;
  for (size_t i = 0; i < errors.size(); ++i) {
    RIR_RETURN_IF_ERROR(errors[i]);
    set.summary.labelled_images += labelled[i];
  }
  set.summary.images = static_cast<int64_t>(set.frames.size()) *
                       static_cast<int64_t>(set.rig.cameras.size());
  return set;
}

}  // namespace rir
