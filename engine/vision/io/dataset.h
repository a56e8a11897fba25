#pragma once
// Dataset readers: every supported on-disk format becomes a Rig plus a
// random-access sequence of RigFrames in the conventions of types.h
// (BGR8 colour, float-metre depth, int32 labels, b_from_a poses).
//
//   RIR_ASSIGN_OR_RETURN(std::unique_ptr<DatasetReader> reader,
//                        OpenDataset("/data/7scenes", {}));
//   for (int64_t i = 0; i < reader->num_frames(); ++i) {
//     RIR_ASSIGN_OR_RETURN(RigFrame frame, reader->ReadFrame(i));
//   }
//
// Formats (design §5): "rig_sequence" (ours), "tum" (TUM RGB-D),
// "frame_folder" (7-Scenes / 3DMatch / SUN3D), "apc" (Princeton APC 2016),
// "icl" (ICL-NUIM / Open3D folders). One-camera formats become a rig with
// one camera "cam0" whose base_from_camera is the identity; their ground
// truth pose is then world_from_base = world_from_camera.
//
// Selection: the reader exposes the frames first, first+stride, ... up to
// and including `last` (-1 = the end) of the dataset's own frame order.
// Frame i of the reader is the i-th selected frame and gets tick i.
// Opening checks the folder layout and the metadata (rig, intrinsics, pose
// files, timestamps) and fails with a message naming the file; a rig
// sequence's Open also refuses an unfinished folder and listed frames whose
// image files are missing or cut short. ReadFrame checks the images (sizes,
// bit depths, truncation). ReadFrame is const and
// keeps no state, so frames may be read from several threads at once.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

struct DatasetOptions {
  int64_t first = 0;   // first frame (dataset order, from 0)
  int64_t last = -1;   // last frame, inclusive; -1 = the last one
  int64_t stride = 1;  // take every stride-th frame, >= 1
  // Camera names to keep, in this order; empty = all cameras of the rig.
  std::vector<std::string> cameras;
  // Decode the ground-truth label maps (RigFrame::labels). false leaves
  // every label map empty (nullopt) for stages that never look at them
  // (SfM): a third of a rig sequence's PNG decoding. ground_truth().labels
  // still says whether the dataset has them.
  bool labels = true;
};

// Which ground truth the dataset carries.
struct GroundTruthInfo {
  bool poses = false;      // RigFrame::world_from_base / world_from_camera
  bool labels = false;     // RigFrame::labels
  bool instances = false;  // an InstanceTable (instances())
  bool true_rig = false;   // a ground-truth rig besides the nominal one
  // Where the poses come from when that matters ("Open3D reconstruction,
  // not ground truth"); empty otherwise.
  std::string note;
  // "poses", "labels", ... joined by ", " or "none".
  std::string ToString() const;
};

class DatasetReader {
 public:
  virtual ~DatasetReader() = default;

  // "rig_sequence", "tum", "frame_folder", "apc" or "icl".
  virtual std::string format() const = 0;
  const std::string& path() const { return path_; }
  // The rig after the camera selection (cameras in DatasetOptions order).
  const Rig& rig() const { return rig_; }
  // The ground-truth rig when the dataset has one (simulator), else rig().
  const Rig& true_rig() const { return true_rig_ ? *true_rig_ : rig_; }
  int64_t num_frames() const { return static_cast<int64_t>(frames_.size()); }
  // Timestamp of selected frame i, without reading images.
  double timestamp_s(int64_t i) const { return timestamps_.at(frames_.at(i)); }
  // Dataset frame index (before selection) of selected frame i.
  int64_t dataset_index(int64_t i) const { return frames_.at(i); }
  const GroundTruthInfo& ground_truth() const { return ground_truth_; }
  const std::optional<InstanceTable>& instances() const { return instances_; }

  // Ground-truth world_from_base of selected frame i, without reading
  // images (nullopt when the frame has none).
  std::optional<Rigid3d> world_from_base(int64_t i) const {
    return DatasetWorldFromBase(frames_.at(i));
  }

  // Reads selected frame i in [0, num_frames()); tick = i.
  StatusOr<RigFrame> ReadFrame(int64_t i) const;

 protected:
  // Reads dataset frame `index` (all rig cameras of the dataset, in the
  // dataset's camera order before selection) without tick; the base class
  // applies the camera selection and fills tick and timestamp.
  virtual StatusOr<RigFrame> ReadDatasetFrame(int64_t index) const = 0;
  virtual std::optional<Rigid3d> DatasetWorldFromBase(int64_t index) const = 0;

  // For subclasses' Open: sets the full rig and per-frame timestamps, then
  // applies `options` (range, stride, cameras). Fails on an empty selection,
  // a bad range or an unknown camera, naming the dataset path.
  Status Finish(const Rig& full_rig, std::vector<double> timestamps_s,
                const DatasetOptions& options);

  std::string path_;
  GroundTruthInfo ground_truth_;
  std::optional<InstanceTable> instances_;
  std::optional<Rig> true_rig_;  // already camera-selected by Finish

 private:
  Rig rig_;
  std::vector<int> camera_map_;  // selected camera -> dataset camera
  std::vector<double> timestamps_;
  std::vector<int64_t> frames_;
};

// Which format the folder holds, by its marker files; kNotFound for a
// missing folder, kInvalidArgument (listing what was looked for) otherwise.
StatusOr<std::string> DetectDatasetFormat(const std::string& path);

// Opens `path` with the reader of `format` ("auto" = DetectDatasetFormat).
StatusOr<std::unique_ptr<DatasetReader>> OpenDataset(
    const std::string& path, const DatasetOptions& options,
    const std::string& format = "auto");

// For reader implementations: constructs a `Reader` (a DatasetReader with
// `Status Open(path, options)`) and opens it.
template <typename Reader>
StatusOr<std::unique_ptr<DatasetReader>> MakeOpenedReader(
    const std::string& path, const DatasetOptions& options) {
  auto reader = std::make_unique<Reader>();
  RIR_RETURN_IF_ERROR(reader->Open(path, options));
  return std::unique_ptr<DatasetReader>(std::move(reader));
}

// The readers, one per format (reader_<format>.cc).
StatusOr<std::unique_ptr<DatasetReader>> OpenRigSequence(
    const std::string& path, const DatasetOptions& options);
StatusOr<std::unique_ptr<DatasetReader>> OpenTumRgbd(
    const std::string& path, const DatasetOptions& options);
StatusOr<std::unique_ptr<DatasetReader>> OpenFrameFolder(
    const std::string& path, const DatasetOptions& options);
StatusOr<std::unique_ptr<DatasetReader>> OpenApc(const std::string& path,
                                                 const DatasetOptions& options);
StatusOr<std::unique_ptr<DatasetReader>> OpenIcl(const std::string& path,
                                                 const DatasetOptions& options);

// Ground-truth world_from_camera of one camera: the frame's per-camera pose
// if set, else world_from_base * base_from_camera of `rig`.
std::optional<Rigid3d> WorldFromCamera(const RigFrame& frame, const Rig& rig,
                                       int camera);

// Helpers shared by the readers.

// Files `dir`/<prefix><digits><suffix>, sorted by their number.
struct NumberedFile {
  int64_t number = 0;
  std::string path;
};
std::vector<NumberedFile> ListNumberedFiles(const std::string& dir,
                                            const std::string& prefix,
                                            const std::string& suffix);

// The intrinsics file of a frame folder: `folder`/camera-intrinsics.txt,
// else the one in its parent (7-Scenes keeps it per sequence, 3DMatch per
// scene). kNotFound names both places.
StatusOr<std::string> FrameFolderIntrinsicsPath(const std::string& folder);

// A one-camera rig "cam0" (identity base_from_camera) from a 3x3
// intrinsics matrix; depth range 0.1..10 m, wide enough not to drop the
// data of any Kinect-class sensor.
Rig OneCameraRig(const Eigen::Matrix3d& k, int width, int height,
                 double depth_png_scale);

}  // namespace rir
