#include "engine/vision/io/reader_base.h"

#include <filesystem>
#include <utility>

#include "engine/vision/io/trajectory_io.h"

namespace rir {
namespace fs = std::filesystem;

Status FolderReader::OpenFolder(const std::string& path,
                                const DatasetOptions& options,
                                const std::string& what) {
  path_ = path;
  read_labels_ = options.labels;
  std::error_code ec;
  if (!fs::is_directory(path, ec)) {
    return NotFoundError(path + ": no such " + what);
  }
  return Status::Ok();
}

StatusOr<std::vector<NumberedFile>> FolderReader::ListFrameFiles(
    const std::string& dir, const std::string& prefix,
    const std::vector<std::string>& suffixes, const std::string& expected) {
  for (const std::string& suffix : suffixes) {
    std::vector<NumberedFile> files = ListNumberedFiles(dir, prefix, suffix);
    if (!files.empty()) return files;
  }
  return InvalidArgumentError(dir + ": the sequence is empty (no " + expected +
                              ")");
}

bool FolderReader::ReadsLabels(const std::string& file) const {
  std::error_code ec;
  return read_labels_ && ground_truth_.labels && fs::exists(file, ec);
}

Eigen::Matrix3d OneCameraReader::DefaultKinectIntrinsics() {
  Eigen::Matrix3d k;
  k << 525.0, 0, 319.5, 0, 525.0, 239.5, 0, 0, 1;
  return k;
}

StatusOr<Eigen::Matrix3d> OneCameraReader::ReadOptionalIntrinsics(
    const Eigen::Matrix3d& fallback) const {
  const std::string file = path_ + "/camera-intrinsics.txt";
  std::error_code ec;
  if (!fs::exists(file, ec)) return fallback;
  RIR_ASSIGN_OR_RETURN(Eigen::MatrixXd m, ReadMatrixFile(file, 3, 3));
  return Eigen::Matrix3d(m);
}

ImageSize OneCameraReader::CameraSize() const {
  const Camera& cam = rig().cameras[0];
  return ImageSize{cam.width, cam.height};
}

RigFrame OneCameraReader::OneCameraFrame(int64_t index, RgbdImage image,
                                         std::optional<LabelMap> labels) const {
  RigFrame frame;
  frame.images.push_back(std::move(image));
  frame.world_from_base = poses_[index];
  frame.world_from_camera.push_back(poses_[index]);
  frame.labels.push_back(std::move(labels));
  return frame;
}

}  // namespace rir
