#include "engine/vision/io/apc_labels.h"

#include <algorithm>
#include <sstream>

namespace rir {
namespace {

struct ApcObject {
  int index;
  const char* name;
};

// APC 2016 object indices that the data we have verifies. Sources: the
// README of ../shared/data/real (apc2016-shelf-scene0000: "object index =
// value / 6 ... 8 creativity_chenille_stems, 19 i_am_a_bunny_book,
// 22 kleenex_tissue_box, 24 laugh_out_loud_joke_book"), and the scene
// itself: its segm images hold exactly the values 0, 48, 114, 132 and 144,
// and each object's network mask (masks/) overlaps its decoded region most
// (apc_labels_test checks both).
//
// The full 39-object list is NOT verified. The list here is written from
// memory; a nearly alphabetical list in andyzeng/apc-vision-toolbox
// (ros-packages/catkin_ws/src/marvin_convnet/src/detect.cu, the FCN's class
// order) agrees with it on these four indices but orders command_hooks and
// cool_shot_glue_sticks the other way round, and nothing here says the segm
// values use the FCN's order. So only these four are kept: a scene with
// another object fails to open with a message saying so; add its index
// here once a labelled scene confirms it.
constexpr ApcObject kVerifiedObjects[] = {
    {8, "creativity_chenille_stems"},
    {19, "i_am_a_bunny_book"},
    {22, "kleenex_tissue_box"},
    {24, "laugh_out_loud_joke_book"},
};

}  // namespace

std::optional<int> VerifiedApcIndex(const std::string& object_name) {
  for (const ApcObject& object : kVerifiedObjects) {
    if (object_name == object.name) return object.index;
  }
  return std::nullopt;
}

std::string VerifiedApcObjectList() {
  std::string list;
  for (const ApcObject& object : kVerifiedObjects) {
    if (!list.empty()) list += ", ";
    list += std::to_string(object.index) + " " + object.name;
  }
  return list;
}

StatusOr<ApcLabelDecoder> ApcLabelDecoder::Create(
    const std::vector<std::string>& scene_objects,
    const std::string& scene_file) {
  ApcLabelDecoder decoder;
  decoder.objects_ = scene_objects;
  std::vector<int> indices;
  for (const std::string& name : scene_objects) {
    const std::optional<int> index = VerifiedApcIndex(name);
    if (!index) {
      return InvalidArgumentError(
          scene_file + ": object '" + name +
          "' has no verified APC 2016 label index (verified: " +
          VerifiedApcObjectList() + "; see engine/vision/io/apc_labels.cc)");
    }
    if (std::find(indices.begin(), indices.end(), *index) != indices.end()) {
      return InvalidArgumentError(scene_file + ": object '" + name +
                                  "' is listed twice");
    }
    indices.push_back(*index);
  }
  const int max_index =
      indices.empty() ? 0 : *std::max_element(indices.begin(), indices.end());
  decoder.lut_.assign(static_cast<size_t>(max_index) * kApcSegmStep + 1, -1);
  decoder.lut_[0] = 0;
  for (size_t i = 0; i < indices.size(); ++i) {
    decoder.lut_[static_cast<size_t>(indices[i]) * kApcSegmStep] =
        static_cast<int32_t>(i + 1);
  }
  return decoder;
}

StatusOr<cv::Mat> ApcLabelDecoder::Decode(const cv::Mat& values,
                                          const std::string& file) const {
  if (values.type() != CV_32SC1) {
    return InvalidArgumentError(file +
                                ": label values must be CV_32SC1, got "
                                "OpenCV type " +
                                std::to_string(values.type()));
  }
  cv::Mat ids(values.size(), CV_32SC1);
  const int32_t lut_size = static_cast<int32_t>(lut_.size());
  for (int r = 0; r < values.rows; ++r) {
    const int32_t* in = values.ptr<int32_t>(r);
    int32_t* out = ids.ptr<int32_t>(r);
    for (int c = 0; c < values.cols; ++c) {
      const int32_t value = in[c];
      const int32_t id =
          value >= 0 && value < lut_size ? lut_[value] : int32_t{-1};
      if (id >= 0) {
        out[c] = id;
        continue;
      }
      // Only the error path explains the value.
      std::ostringstream m;
      m << file << ": label value " << value << " at (" << c << ", " << r
        << ") is not 0 or 6 x the APC index of an object of this scene (";
      if (value % kApcSegmStep != 0 || value <= 0) {
        m << "not a positive multiple of 6";
      } else {
        const int index = value / kApcSegmStep;
        std::string name;
        for (const ApcObject& object : kVerifiedObjects) {
          if (object.index == index) name = object.name;
        }
        m << "index " << index << " is "
          << (name.empty() ? "not a verified APC object"
                           : name + ", which the scene does not list");
      }
      m << ")";
      return InvalidArgumentError(m.str());
    }
  }
  return ids;
}

}  // namespace rir
