#include "plugins/recognition/pipeline/request_bundle.h"

#include <filesystem>

#include "engine/runtime/report.h"
#include "engine/vision/io/annotation_bundle.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/labelme.h"

namespace rir::recognition {

Status WriteRequestBundle(const std::string& dir, const std::string& source,
                          const std::vector<std::string>& cameras,
                          const std::vector<std::string>& categories,
                          const std::vector<RequestView>& views) {
  namespace fs = std::filesystem;
  if (views.empty()) return Status::Ok();
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "tasks", ec);
  if (ec) {
    return InternalError(dir + "/tasks: cannot create: " + ec.message());
  }
  AnnotationBundle bundle;
  bundle.source =
      source.empty() ? "" : fs::absolute(source).lexically_normal().string();
  bundle.source_format = "rig_sequence";
  bundle.selection = "annotation requests of recognition/WriteTestRun";
  bundle.cameras = cameras;
  bundle.categories = categories;
  for (const RequestView& v : views) {
    const AnnotationTask t =
        MakeAnnotationTask(v.camera, v.tick, v.color.cols, v.color.rows);
    RIR_RETURN_IF_ERROR(WriteImageAtomically(dir + "/" + t.image, v.color));
    const std::string json = dir + "/" + t.annotation;
    if (!fs::exists(json)) {
      LabelMeDocument doc;
      doc.image_path = fs::path(t.image).filename().string();
      doc.image_width = t.width;
      doc.image_height = t.height;
      for (size_t i = 0; i < v.regions.size(); ++i) {
        LabelMeShape shape;
        shape.label = kUnansweredLabel;
        shape.group_id = static_cast<int>(i) + 1;
        for (const cv::Point& p : v.regions[i].outline_px) {
          shape.points.emplace_back(p.x, p.y);
        }
        doc.shapes.push_back(std::move(shape));
      }
      RIR_RETURN_IF_ERROR(WriteLabelMe(doc, json));
    }
    bundle.tasks.push_back(t);
  }
  std::string cats;
  for (const std::string& c : categories) cats += c + "\n";
  RIR_RETURN_IF_ERROR(WriteFileAtomically(dir + "/categories.txt", cats));
  return WriteFileAtomically(dir + "/tasks.json",
                             FormatAnnotationBundle(bundle));
}

}  // namespace rir::recognition
