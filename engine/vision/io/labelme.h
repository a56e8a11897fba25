#pragma once
// LabelMe JSON annotations (design §5) and COCO JSON export.
//
// A LabelMe file describes one image:
//   {"version": "5.2.1", "imagePath": "000012.png", "imageWidth": 640,
//    "imageHeight": 480, "imageData": null,
//    "shapes": [{"label": "mug", "points": [[x, y], ...], "group_id": 3,
//                "shape_type": "polygon", "flags": {}}, ...]}
// Points are pixel coordinates (x = column, y = row, pixel centres at
// integers, as in camera_model.h). Shapes with the same group_id are parts
// of one object instance (an occluded object drawn as two polygons); a
// shape without group_id (null) is an instance of its own. Group ids are
// local to the image: a human labelling one image knows no global ids.
//
// Validation (every error names the file and, for shapes, "shapes[i]"):
// bad JSON; missing or mistyped keys; an imagePath whose file name differs
// from the expected image; imageWidth/imageHeight outside 1..100000 or
// differing from the image; a number too large for a double;
// shape_type other than polygon (>= 3 points) or rectangle (2 corners);
// a polygon with fewer than 3 points; a point outside the image
// ([-0.5, width - 0.5] x [-0.5, height - 0.5]); an empty label; two shapes
// of one group_id with different labels.
//
// nlohmann-json is an implementation detail: it stays out of this header.

#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/labels/annotation_types.h"

namespace rir {

struct LabelMeShape {
  std::string label;                // category name as the human wrote it
  std::vector<cv::Point2d> points;  // polygon vertices, pixels
  int group_id = -1;                // -1 = none (JSON null)
  std::string shape_type = "polygon";
};

struct LabelMeDocument {
  std::string version = "5.2.1";
  std::string image_path;  // file name of the image, relative to the JSON
  int image_width = 0, image_height = 0;
  std::vector<LabelMeShape> shapes;  // drawing order: later ones on top
};

// Annotated images of a run, keyed by image, plus the place's category list
// (what annotators pick from; names as written there are canonical).
struct AnnotationSet {
  std::vector<std::string> camera_names;  // rig order
  std::map<ImageKey, LabelMeDocument> images;
  std::vector<std::string> categories;
};

// What the reader checks the file against. Empty name / 0 size: not checked.
struct LabelMeExpectation {
  std::string image_name;  // compared with the file name of imagePath
  int width = 0, height = 0;
};

StatusOr<LabelMeDocument> ParseLabelMe(const std::string& text,
                                       const std::string& source,
                                       const LabelMeExpectation& expect = {});
StatusOr<LabelMeDocument> ReadLabelMe(const std::string& path,
                                      const LabelMeExpectation& expect = {});
// The checks of the reader on a document in memory (e.g. before writing).
Status CheckLabelMe(const LabelMeDocument& doc, const std::string& source,
                    const LabelMeExpectation& expect = {});

std::string FormatLabelMe(const LabelMeDocument& doc);
// Checks, then writes atomically: a bad document never replaces a file.
Status WriteLabelMe(const LabelMeDocument& doc, const std::string& path);

// An image's polygons as a label map with local instance ids 1..n, in order
// of first appearance of each instance (a group_id, or a shape without
// one); `labels` maps local id -> the shape's label. Later shapes paint
// over earlier ones. Polygons are filled by cv::fillPoly at 1/8 pixel.
struct RasterizedLabelMe {
  cv::Mat ids;  // CV_32SC1, image size, 0 = no label
  std::map<int32_t, std::string> labels;
  std::map<int32_t, std::vector<int>> shapes;  // local id -> shape indices
};
StatusOr<RasterizedLabelMe> RasterizeLabelMe(const LabelMeDocument& doc,
                                             const std::string& source);

// The category of the place's list that a human-written label means:
// labels are compared after lower-casing, trimming, treating '_' and '-' as
// spaces and collapsing runs of spaces, and a plural "s"/"es" is dropped
// when only the singular matches ("Coffee_Mugs" -> "coffee mug"). A label
// that matches nothing comes back normalised, so that two humans who type
// one new name still agree.
std::string CanonicalCategory(const std::string& written,
                              const std::vector<std::string>& categories);

// COCO JSON ("images", "annotations", "categories") of the annotated images
// of `set`: one annotation per instance (its polygons as "segmentation",
// "bbox" [x, y, w, h] and "area" in pixels from the rasterised mask),
// category ids 1.. in the order of `categories` followed by any label not
// in that list. Image file names are "<camera>/NNNNNN.png".
StatusOr<std::string> FormatCocoJson(const AnnotationSet& set);
Status WriteCocoJson(const AnnotationSet& set, const std::string& path);

}  // namespace rir

RIR_DECLARE_TYPE_KEY(rir::AnnotationSet, "rir.AnnotationSet");
