#include "engine/vision/place/place_labels.h"

#include <filesystem>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"

namespace rir {

std::map<ImageKey, std::string> ListLabelMaps(
    const std::string& labels_dir,
    const std::vector<std::string>& camera_names) {
  std::map<ImageKey, std::string> files;
  for (size_t c = 0; c < camera_names.size(); ++c) {
    for (const NumberedFile& f :
         ListNumberedFiles(labels_dir + "/" + camera_names[c], "", ".png")) {
      if (std::filesystem::path(f.path).filename().string().size() != 10) {
        continue;
      }
      files[ImageKey{f.number, static_cast<int>(c)}] = f.path;
    }
  }
  return files;
}

StatusOr<PlaceLabels> PlaceLabels::Open(
    const std::string& labels_dir, const std::string& instances_path,
    const std::vector<std::string>& camera_names) {
  PlaceLabels out;
  out.labels_dir_ = labels_dir;
  RIR_ASSIGN_OR_RETURN(out.instances_, ReadInstanceTable(instances_path));
  out.files_ = ListLabelMaps(labels_dir, camera_names);
  if (out.files_.empty()) {
    return NotFoundError("no label maps <camera>/NNNNNN.png in " + labels_dir);
  }
  return out;
}

StatusOr<PlaceLabels> PlaceLabels::FromArtifacts(
    const ArtifactList& files, const std::vector<std::string>& camera_names,
    const std::string& port) {
  RIR_ASSIGN_OR_RETURN(const Artifact* labels,
                       RequireArtifact(files, "labels", port));
  RIR_ASSIGN_OR_RETURN(const Artifact* instances,
                       RequireArtifact(files, "instances", port));
  StatusOr<PlaceLabels> out = Open(labels->path, instances->path, camera_names);
  if (!out.ok()) return out.status().WithContext(port);
  return out;
}

std::vector<ImageKey> PlaceLabels::keys() const {
  std::vector<ImageKey> keys;
  keys.reserve(files_.size());
  for (const auto& [key, path] : files_) keys.push_back(key);
  return keys;
}

StatusOr<cv::Mat> PlaceLabels::Read(const ImageKey& key) const {
  auto it = files_.find(key);
  if (it == files_.end()) {
    return NotFoundError("no label map for tick " + std::to_string(key.tick) +
                         " camera " + std::to_string(key.camera) + " in " +
                         labels_dir_);
  }
  return ReadLabelImage(it->second);
}

StatusOr<cv::Mat> PlaceLabels::ReadIfAny(const ImageKey& key) const {
  if (!Has(key)) return cv::Mat();
  return Read(key);
}

StatusOr<std::optional<PlaceLabels>> OpenLabelsInput(
    NodeContext& ctx, const SideIn<ArtifactList>& port,
    const std::vector<std::string>& camera_names) {
  if (!ctx.IsConnected(port)) return std::optional<PlaceLabels>();
  RIR_ASSIGN_OR_RETURN(const ArtifactList* files, ctx.Input(port));
  RIR_ASSIGN_OR_RETURN(
      PlaceLabels labels,
      PlaceLabels::FromArtifacts(*files, camera_names, port.name()));
  return std::optional<PlaceLabels>(std::move(labels));
}

LabelledView LoadLabelledView(const FrameViews& views, const View& view,
                              const PlaceLabels* labels, ViewLabels from) {
  LabelledView out;
  const bool from_place =
      from == ViewLabels::kPlaceRequired || from == ViewLabels::kPlaceIfAny;
  if (from_place && labels == nullptr) {
    out.status = InternalError("LoadLabelledView: no place labels given");
    return out;
  }
  if (from == ViewLabels::kPlaceRequired && !labels->Has(view.key)) {
    out.no_map = true;
    return out;
  }
  StatusOr<ViewImages> images = views.Load(view);
  if (!images.ok()) {
    out.status = images.status();
    return out;
  }
  out.images = std::move(*images);
  if (from_place) {
    StatusOr<cv::Mat> ids = labels->ReadIfAny(view.key);
    if (!ids.ok()) {
      out.status = ids.status();
      return out;
    }
    out.ids = std::move(*ids);
  } else if (from == ViewLabels::kTruth && out.images.truth != nullptr) {
    out.ids = out.images.truth->ids;
  }
  return out;
}

}  // namespace rir
