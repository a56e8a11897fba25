#pragma once
// Ground-truth labels of Princeton APC 2016 scenes (apc-vision-toolbox
// layout): segm/frame-NNNNNN.segm.png stores 6 x the APC object index per
// pixel (0 = background). ApcLabelDecoder turns those values into the
// instance ids of one scene (1..N in the order of its cam.info.txt object
// list) through a lookup table built once per scene.
//
// Only APC indices that can be checked against the data we have are known
// (see apc_labels.cc for the evidence); a scene naming any other object is
// rejected with an error that says so, rather than decoded with a guess.

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/runtime/status.h"

namespace rir {

// Value step of the segm images: value = kApcSegmStep * APC index.
inline constexpr int kApcSegmStep = 6;

// The APC 2016 index (>= 1) of an object name, when it is verified.
std::optional<int> VerifiedApcIndex(const std::string& object_name);

// The verified object names, in index order ("a, b, c"), for messages.
std::string VerifiedApcObjectList();

class ApcLabelDecoder {
 public:
  // `scene_objects` in the order of the scene's object list; instance id
  // i + 1 is scene_objects[i]. Errors (an unverified or repeated name) name
  // `scene_file` and the object.
  static StatusOr<ApcLabelDecoder> Create(
      const std::vector<std::string>& scene_objects,
      const std::string& scene_file);

  // values: CV_32SC1 stored label values (as ReadLabelImage returns them).
  // Returns CV_32SC1 instance ids, 0 = background. A value that is not
  // 0 or 6 x the index of one of the scene's objects is an error naming
  // `file`, the pixel (column, row), the value and what it would mean.
  StatusOr<cv::Mat> Decode(const cv::Mat& values,
                           const std::string& file) const;

  // Instance id of a stored value, or -1 when the value is not valid here.
  int32_t InstanceOf(int32_t value) const {
    return value >= 0 && value < static_cast<int32_t>(lut_.size()) ? lut_[value]
                                                                   : -1;
  }

 private:
  std::vector<std::string> objects_;
  std::vector<int32_t> lut_;  // stored value -> instance id, -1 = invalid
};

}  // namespace rir
