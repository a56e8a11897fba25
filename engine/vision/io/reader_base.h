#pragma once
// What the dataset readers (reader_<format>.cc) share, so that each of them
// holds only its format: FolderReader checks the dataset folder and lists
// numbered image files with one error wording for every format;
// OneCameraReader adds, for the formats of one camera "cam0", the optional
// camera-intrinsics.txt, the per-frame poses and the assembly of a RigFrame
// from that camera's image. The public interface stays DatasetReader
// (dataset.h); this header is for reader implementations only.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/types.h"

namespace rir {

class FolderReader : public DatasetReader {
 protected:
  // Starts Open: records `path` and DatasetOptions::labels, and checks that
  // `path` is a folder (kNotFound "<path>: no such <what>" otherwise, e.g.
  // what = "TUM sequence folder").
  Status OpenFolder(const std::string& path, const DatasetOptions& options,
                    const std::string& what);

  // The files `dir`/<prefix><digits><suffix> sorted by number, for the
  // first of `suffixes` that has any (".png" before ".jpg", say); none is
  // kInvalidArgument "<dir>: the sequence is empty (no <expected>)".
  static StatusOr<std::vector<NumberedFile>> ListFrameFiles(
      const std::string& dir, const std::string& prefix,
      const std::vector<std::string>& suffixes, const std::string& expected);

  // Whether ReadDatasetFrame decodes the label image `file`: labels are
  // asked for (DatasetOptions::labels), the dataset has them
  // (ground_truth_.labels) and this frame's file exists.
  bool ReadsLabels(const std::string& file) const;

 private:
  bool read_labels_ = true;  // DatasetOptions::labels
};

// A dataset of one camera "cam0" (OneCameraRig): its ground-truth pose per
// dataset frame (world_from_camera = world_from_base) is in poses_.
class OneCameraReader : public FolderReader {
 protected:
  // fx = fy = 525, cx = 319.5, cy = 239.5: the Kinect-class default of
  // TUM's ROS driver and of Open3D, for folders without intrinsics.
  static Eigen::Matrix3d DefaultKinectIntrinsics();

  // The 3x3 of path()/camera-intrinsics.txt when the file exists, else
  // `fallback`; a malformed file is an error naming it.
  StatusOr<Eigen::Matrix3d> ReadOptionalIntrinsics(
      const Eigen::Matrix3d& fallback) const;

  // The size of cam0; ReadFrame's images must have it.
  ImageSize CameraSize() const;

  // The dataset frame of cam0's `image` with its ground truth:
  // world_from_base = world_from_camera = poses_[index], and `labels`.
  RigFrame OneCameraFrame(int64_t index, RgbdImage image,
                          std::optional<LabelMap> labels = std::nullopt) const;

  std::optional<Rigid3d> DatasetWorldFromBase(int64_t index) const override {
    return poses_[index];
  }

  std::vector<std::optional<Rigid3d>> poses_;  // by dataset frame index
};

}  // namespace rir
