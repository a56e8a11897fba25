// COCO JSON export of an AnnotationSet (declared in labelme.h).

#include <algorithm>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/runtime/report.h"
#include "engine/vision/io/labelme.h"

namespace rir {

StatusOr<std::string> FormatCocoJson(const AnnotationSet& set) {
  using nlohmann::json;
  std::map<std::string, int> category_ids;
  json categories = json::array();
  auto category_id = [&](const std::string& name) {
    auto it = category_ids.find(name);
    if (it != category_ids.end()) return it->second;
    const int id = static_cast<int>(category_ids.size()) + 1;
    category_ids[name] = id;
    categories.push_back({{"id", id}, {"name", name}, {"supercategory", ""}});
    return id;
  };
  for (const std::string& name : set.categories) category_id(name);

  json images = json::array();
  json annotations = json::array();
  int image_id = 0, annotation_id = 0;
  for (const auto& [key, doc] : set.images) {
    ++image_id;
    const std::string name = ImageKeyName(key, set.camera_names);
    RIR_ASSIGN_OR_RETURN(RasterizedLabelMe raster, RasterizeLabelMe(doc, name));
    images.push_back({{"id", image_id},
                      {"file_name", name + ".png"},
                      {"width", doc.image_width},
                      {"height", doc.image_height},
                      {"tick", key.tick},
                      {"camera", key.camera}});
    for (const auto& [local_id, shape_indices] : raster.shapes) {
      // Area and box come from the mask, so overlapping shapes drawn later
      // are not counted twice.
      const cv::Mat mask = raster.ids == local_id;
      const int area = cv::countNonZero(mask);
      if (area == 0) continue;  // fully painted over by later shapes
      const cv::Rect box = cv::boundingRect(mask);
      json segmentation = json::array();
      for (int i : shape_indices) {
        const LabelMeShape& shape = doc.shapes[i];
        json poly = json::array();
        std::vector<cv::Point2d> pts = shape.points;
        if (shape.shape_type == "rectangle") {
          const cv::Point2d a = pts[0], b = pts[1];
          pts = {a, {b.x, a.y}, b, {a.x, b.y}};
        }
        for (const cv::Point2d& p : pts) {
          poly.push_back(p.x);
          poly.push_back(p.y);
        }
        segmentation.push_back(poly);
      }
      annotations.push_back(
          {{"id", ++annotation_id},
           {"image_id", image_id},
           {"category_id", category_id(raster.labels.at(local_id))},
           {"segmentation", segmentation},
           {"area", area},
           {"bbox", {box.x, box.y, box.width, box.height}},
           {"iscrowd", 0},
           {"instance_local_id", local_id}});
    }
  }
  json root = {{"info", {{"description", "rir annotations"}}},
               {"images", images},
               {"annotations", annotations},
               {"categories", categories}};
  return root.dump(1) + "\n";
}

Status WriteCocoJson(const AnnotationSet& set, const std::string& path) {
  StatusOr<std::string> text = FormatCocoJson(set);
  if (!text.ok()) return text.status().WithContext("COCO export to " + path);
  return WriteFileAtomically(path, *text);
}

}  // namespace rir
