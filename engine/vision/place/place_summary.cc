#include "engine/vision/place/place_summary.h"

#include <cstdarg>
#include <cstdio>
#include <filesystem>

#include "engine/vision/io/ply_writer.h"
#include "engine/vision/place/background_model.h"
#include "engine/vision/place/keyframes.h"
#include "engine/vision/place/object_library.h"

namespace rir {
namespace {

namespace fs = std::filesystem;

std::string Format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string Format(const char* fmt, ...) {
  char text[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(text, sizeof(text), fmt, args);
  va_end(args);
  return text;
}

Status SummariseKeyframes(const std::string& dir,
                          std::vector<std::string>* lines) {
  RIR_ASSIGN_OR_RETURN(const KeyframeSummary s, ReadKeyframeSummary(dir));
  lines->push_back(Format(
      "  keyframes:  %lld rig frames of %lld (%lld images, %lld labelled), "
      "%d cameras %dx%d, surface coverage %.4f (target %.4f, %.3f m voxels)",
      static_cast<long long>(s.keyframes),
      static_cast<long long>(s.candidate_frames),
      static_cast<long long>(s.images),
      static_cast<long long>(s.labelled_images), s.num_cameras, s.width,
      s.height, s.coverage, s.coverage_target, s.voxel_size_m));
  return Status::Ok();
}

Status SummariseObjects(const std::string& dir,
                        std::vector<std::string>* lines) {
  RIR_ASSIGN_OR_RETURN(const ObjectLibrary library, LoadObjectLibrary(dir));
  const ObjectLibrarySummary s = Summarize(library);
  lines->push_back(Format(
      "  objects:    %d movable objects, %d clusters, %lld keypoints, %d "
      "look-alike pairs (%s)",
      s.objects, s.clusters, static_cast<long long>(s.points),
      s.look_alike_pairs, s.made_by.c_str()));
  return Status::Ok();
}

Status SummariseCloud(const std::string& path,
                      std::vector<std::string>* lines) {
  RIR_ASSIGN_OR_RETURN(const LabelledCloud cloud, ReadLabelledPly(path));
  int64_t labelled = 0;
  for (int32_t id : cloud.instances) labelled += id != 0;
  lines->push_back(Format("  cloud:      %zu points, %lld labelled, %zu "
                          "categories",
                          cloud.points.size(),
                          static_cast<long long>(labelled),
                          cloud.category_names.size()));
  return Status::Ok();
}

Status SummariseBackground(const PlaceManifestFile& place,
                           std::vector<std::string>* lines) {
  RIR_ASSIGN_OR_RETURN(const std::string bt, place.Require("background"));
  RIR_ASSIGN_OR_RETURN(const std::string labels,
                       place.Require("background_labels"));
  RIR_ASSIGN_OR_RETURN(const BackgroundModel model, LoadBackground(bt, labels));
  lines->push_back("  background: " + model.Summary().ToString());
  return Status::Ok();
}

}  // namespace

const std::vector<std::string>& PlaceModelEntries() {
  static const std::vector<std::string> names = {
      "keyframes", "background", "background_labels", "objects", "cloud"};
  return names;
}

Status SummarisePlaceModel(const PlaceManifestFile& place,
                           std::vector<std::string>* lines) {
  Status first = Status::Ok();
  auto keep = [&first](Status s) {
    if (first.ok() && !s.ok()) first = std::move(s);
  };
  lines->push_back("place model:");
  std::vector<std::string> missing;
  for (const std::string& name : PlaceModelEntries()) {
    if (place.Find(name) == nullptr) missing.push_back(name);
  }
  if (!missing.empty()) {
    std::string names;
    for (const std::string& m : missing) names += (names.empty() ? "" : ", ") + m;
    lines->push_back("  missing:    " + names +
                     " (graphs/build_place_model.yaml builds them)");
  }
  for (const auto& [name, summarise] :
       std::vector<std::pair<std::string,
                             Status (*)(const std::string&,
                                        std::vector<std::string>*)>>{
           {"keyframes", &SummariseKeyframes},
           {"objects", &SummariseObjects},
           {"cloud", &SummariseCloud}}) {
    if (place.Find(name) == nullptr) continue;
    StatusOr<std::string> path = place.Require(name);
    if (!path.ok()) {
      keep(path.status());
      continue;
    }
    keep(summarise(*path, lines));
  }
  if (place.Find("background") != nullptr ||
      place.Find("background_labels") != nullptr) {
    keep(SummariseBackground(place, lines));
  }
  return first;
}

StatusOr<int64_t> ExportPlaceModel(const PlaceManifestFile& place,
                                   const std::string& dir) {
  RIR_ASSIGN_OR_RETURN(const std::string objects,
                       place.Require("objects",
                                     "graphs/build_place_model.yaml builds it"));
  RIR_ASSIGN_OR_RETURN(const ObjectLibrary library, LoadObjectLibrary(objects));
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return InvalidArgumentError(dir + ": " + ec.message());
  RIR_ASSIGN_OR_RETURN(const int files, ExportObjectPly(library, dir));
  return static_cast<int64_t>(files);
}

}  // namespace rir
