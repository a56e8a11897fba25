#include "engine/vision/place/label_map_writer.h"

#include "engine/runtime/report.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/place/place_manifest.h"

namespace rir {

StatusOr<LabelMapWriter> LabelMapWriter::Open(const std::string& dir,
                                              std::vector<std::string> cameras,
                                              std::string made_by,
                                              const std::string& param) {
  if (dir.empty()) {
    return InvalidArgumentError("param " + param +
                                ": required (the folder of the label maps)");
  }
  RIR_RETURN_IF_ERROR(RefuseRigSequence(dir, param));
  RIR_RETURN_IF_ERROR(RemovePlaceManifest(dir));
  LabelMapWriter w;
  w.dir_ = dir;
  w.cameras_ = std::move(cameras);
  w.made_by_ = std::move(made_by);
  return w;
}

std::string LabelMapWriter::PathOf(const ImageKey& key) const {
  return dir_ + "/labels/" + ImageKeyName(key, cameras_) + ".png";
}

Status LabelMapWriter::Write(const ImageKey& key, const cv::Mat& ids) {
  RIR_ASSIGN_OR_RETURN(std::string png, EncodeLabelPng(ids, PathOf(key)));
  return WriteEncoded(key, png);
}

Status LabelMapWriter::WriteEncoded(const ImageKey& key,
                                    const std::string& png) {
  const std::string path = PathOf(key);
  written_.insert(NormalPath(path));
  return WriteFileAtomically(path, png);
}

StatusOr<ArtifactList> LabelMapWriter::Finish(const InstanceTable& instances,
                                              int64_t* stale_removed) {
  RIR_ASSIGN_OR_RETURN(
      *stale_removed,
      RemoveStaleNumbered(dir_ + "/labels", cameras_, ".png", written_));
  RIR_RETURN_IF_ERROR(WriteInstanceTable(instances, dir_ + "/instances.yaml"));
  ArtifactList files;
  files.items.push_back(
      {"labels", dir_ + "/labels", true, kLabelsWhat, made_by_, written()});
  files.items.push_back({"instances", dir_ + "/instances.yaml", false,
                         kInstancesWhat, made_by_, -1});
  return files;
}

}  // namespace rir
