#pragma once
// PlaceLabels: the propagated label maps of a place's training images
// (labels/<camera>/NNNNNN.png, NNNNNN = tick, 16-bit global ids, and the
// instance table instances.yaml; docs/architecture.md "The place
// directory"), looked up per image. The place-model builders (keyframes,
// background, object library, dense cloud) read them one image at a time
// beside the frames of the training sequence; only the file list is held.

#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/runtime/node.h"
#include "engine/runtime/ports.h"
#include "engine/runtime/status.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/types.h"

namespace rir {

// The label maps LABELS_DIR/<camera>/NNNNNN.png of the cameras of
// `camera_names` (rig order; a camera without a folder has none), by
// image: only the layout's six-digit names count, another numbered file
// ("12.png") is not a map of the place. Empty when there are none.
std::map<ImageKey, std::string> ListLabelMaps(
    const std::string& labels_dir,
    const std::vector<std::string>& camera_names);

class PlaceLabels {
 public:
  // Lists `labels_dir`/<camera>/NNNNNN.png for the cameras of `camera_names`
  // (rig order; a camera without a folder has no maps) and reads the
  // instance table at `instances_path`. Files of other names are ignored.
  // Fails naming the file when the table cannot be read, and when no map
  // exists at all.
  static StatusOr<PlaceLabels> Open(
      const std::string& labels_dir, const std::string& instances_path,
      const std::vector<std::string>& camera_names);

  // The same from artifact records of kinds "labels" and "instances"
  // (annotation/PropagateLabels' ARTIFACTS); errors name `port`.
  static StatusOr<PlaceLabels> FromArtifacts(
      const ArtifactList& files, const std::vector<std::string>& camera_names,
      const std::string& port);

  const InstanceTable& instances() const { return instances_; }
  const std::string& labels_dir() const { return labels_dir_; }
  // Images with a label map, ascending.
  std::vector<ImageKey> keys() const;
  bool Has(const ImageKey& key) const { return files_.count(key) > 0; }
  // The map of `key` as CV_32SC1 ids (0 = no label). NotFound when the
  // place has no map for the image; other failures name the file.
  StatusOr<cv::Mat> Read(const ImageKey& key) const;
  // The same with an image the place has no map for as an empty Mat.
  StatusOr<cv::Mat> ReadIfAny(const ImageKey& key) const;
  // The instance of `id`, or nullptr (0 and ids missing from the table).
  const InstanceInfo* Find(int32_t id) const { return instances_.Find(id); }

 private:
  std::string labels_dir_;
  InstanceTable instances_;
  std::map<ImageKey, std::string> files_;
};

// The LABELS input `port` of a place-model builder (PropagateLabels'
// records) opened for `camera_names`; nullopt when the port is optional and
// unconnected (the builder then falls back as its contract says).
StatusOr<std::optional<PlaceLabels>> OpenLabelsInput(
    NodeContext& ctx, const SideIn<ArtifactList>& port,
    const std::vector<std::string>& camera_names);

// A training view's images with its label map, as a place-model builder
// reads them (on its read-ahead thread: errors travel in `status`).
struct LabelledView {
  Status status;        // the first failure, naming the file
  bool no_map = false;  // the map was required and the place has none:
                        // nothing was read
  ViewImages images;
  cv::Mat ids;  // CV_32SC1; empty: no labels for the view
};

// Where a builder's label maps come from.
enum class ViewLabels {
  kPlaceRequired,  // the place's map; a view without one is no_map
  kPlaceIfAny,     // the place's map, or empty ids
  kTruth,          // the frame's ground truth, or empty ids
  kNone,           // no labels
};

// Reads `view` from `views` (FrameViews::Load: not thread-safe, so one
// thread reads) and its labels as `from` says; `labels` must be set for
// the kPlace* modes.
LabelledView LoadLabelledView(const FrameViews& views, const View& view,
                              const PlaceLabels* labels, ViewLabels from);

}  // namespace rir
