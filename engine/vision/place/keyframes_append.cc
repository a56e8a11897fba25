// AppendKeyframes (keyframes.h): answered test frames joining a place's
// keyframes, so that later test runs warp their labels like any keyframe's.

#include <yaml-cpp/yaml.h>

#include "engine/runtime/report.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/rig_sequence_writer.h"
#include "engine/vision/place/keyframes.h"

namespace rir {

Status AppendKeyframes(const std::string& dir,
                       const std::vector<AddedKeyframe>& added,
                       const InstanceTable& instances,
                       const std::string& made_by) {
  RIR_ASSIGN_OR_RETURN(KeyframeSet set, LoadKeyframes(dir));
  RIR_ASSIGN_OR_RETURN(std::string yaml_text,
                       ReadImageBytes(dir + "/keyframes.yaml"));
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(dir + "/keyframes.yaml: " + e.what());
  }
  for (size_t k = 0; k < added.size(); ++k) {
    if (added[k].images.size() != set.rig.cameras.size() ||
        (!added[k].labels.empty() &&
         added[k].labels.size() != set.rig.cameras.size())) {
      return InvalidArgumentError(
          dir + ": added keyframe " + std::to_string(k) + " (test tick " +
          std::to_string(added[k].source_tick) +
          ") does not have one image per camera of the keyframes' rig");
    }
  }
  RigSequenceWriterOptions wopts;
  wopts.overwrite = true;
  RIR_ASSIGN_OR_RETURN(
      std::unique_ptr<RigSequenceWriter> writer,
      RigSequenceWriter::Create(dir, set.rig, std::nullopt, wopts));
  RIR_RETURN_IF_ERROR(writer->WriteInstances(instances));
  auto write = [&](int64_t tick, double timestamp_s, const Rigid3d& pose,
                   const std::vector<RgbdImage>& images,
                   const std::vector<cv::Mat>& labels) -> Status {
    RigFrame frame;
    frame.tick = tick;
    frame.timestamp_s = timestamp_s;
    frame.images = images;
    frame.world_from_base = pose;
    frame.labels.assign(images.size(), std::nullopt);
    for (size_t c = 0; c < labels.size(); ++c) {
      if (!labels[c].empty()) frame.labels[c] = LabelMap{labels[c]};
    }
    return writer->Write(frame);
  };
  double last_s = 0;
  for (size_t f = 0; f < set.frames.size(); ++f) {
    const Keyframe& k = set.frames[f];
    RIR_ASSIGN_OR_RETURN(std::shared_ptr<const KeyframeImages> images,
                         set.Images(f));
    RIR_RETURN_IF_ERROR(write(k.tick, k.timestamp_s, k.world_from_base,
                              images->images, images->labels));
    last_s = k.timestamp_s;
  }
  YAML::Node list = root["keyframes"];
  int64_t tick = static_cast<int64_t>(set.frames.size());
  for (const AddedKeyframe& a : added) {
    last_s += 1.0;
    RIR_RETURN_IF_ERROR(
        write(tick, last_s, a.world_from_base, a.images, a.labels));
    int labelled = 0;
    for (const cv::Mat& l : a.labels) labelled += !l.empty();
    YAML::Node e;
    e.SetStyle(YAML::EmitterStyle::Flow);
    e["tick"] = tick;
    e["training_tick"] = -1;
    e["answered_tick"] = a.source_tick;
    e["labelled_images"] = labelled;
    list.push_back(e);
    ++tick;
  }
  root["made_by"] =
      (root["made_by"] ? root["made_by"].as<std::string>() + "; " : "") +
      made_by;
  YAML::Emitter out;
  out << root;
  RIR_RETURN_IF_ERROR(
      WriteFileAtomically(writer->write_path() + "/keyframes.yaml",
                          std::string(out.c_str()) + "\n"));
  return writer->Finish();
}

}  // namespace rir
