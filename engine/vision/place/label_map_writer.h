#pragma once
// LabelMapWriter: writes label maps into a folder in the place-directory
// layout, DIR/labels/<camera>/NNNNNN.png (16-bit ids, NNNNNN = tick) and
// DIR/instances.yaml (docs/architecture.md, "The place directory"), the
// layout evaluation/LabelMetrics and PlaceLabels read. One writer for every
// node that leaves label maps: annotation/PropagateLabels and the
// baselines.
//
// Contract:
//  - Open refuses a rig sequence folder (its labels/ are ground truth;
//    RefuseRigSequence names `param`) and removes DIR/place.yaml, whose
//    counts no longer describe the folder once maps change;
//  - Write writes one map at a time, atomically (WriteLabelImage);
//  - Finish removes the maps NNNNNN.png of the cameras that an earlier run
//    left and this one did not write (their ids belong to another instance
//    table, or their frames were not labelled this time; files of other
//    names stay), writes DIR/instances.yaml and returns the records of
//    DIR/labels (kind labels, count = maps written) and DIR/instances.yaml
//    (kind instances), made_by `made_by`.

#include <cstdint>
#include <opencv2/core.hpp>
#include <set>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/types.h"

namespace rir {

class LabelMapWriter {
 public:
  static StatusOr<LabelMapWriter> Open(const std::string& dir,
                                       std::vector<std::string> cameras,
                                       std::string made_by,
                                       const std::string& param);
  Status Write(const ImageKey& key, const cv::Mat& ids);
  // The same with the map already encoded (EncodeLabelPng, image_io.h).
  Status WriteEncoded(const ImageKey& key, const std::string& png);
  int64_t written() const { return static_cast<int64_t>(written_.size()); }
  // `stale_removed` gets the number of earlier maps removed.
  StatusOr<ArtifactList> Finish(const InstanceTable& instances,
                                int64_t* stale_removed);

 private:
  std::string PathOf(const ImageKey& key) const;
  std::string dir_, made_by_;
  std::vector<std::string> cameras_;
  std::set<std::string> written_;  // lexically normal paths
};

}  // namespace rir
