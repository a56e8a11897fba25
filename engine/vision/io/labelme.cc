#include "engine/vision/io/labelme.h"

#include <cctype>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "engine/runtime/report.h"
#include "engine/vision/io/trajectory_io.h"

namespace rir {
namespace {

using nlohmann::json;

// Largest imageWidth / imageHeight accepted: far above any camera, and small
// enough that a label map of that side is addressable with int.
constexpr int64_t kMaxImageSidePx = 100000;

std::string ShapeWhere(const std::string& source, size_t i) {
  return source + ": shapes[" + std::to_string(i) + "]";
}

std::string FileName(const std::string& path) {
  // LabelMe written on Windows uses backslashes.
  std::string p = path;
  for (char& c : p) {
    if (c == '\\') c = '/';
  }
  return std::filesystem::path(p).filename().string();
}

StatusOr<LabelMeShape> ShapeFromJson(const json& j, const std::string& where) {
  if (!j.is_object()) return InvalidArgumentError(where + ": not an object");
  LabelMeShape shape;
  if (!j.contains("label") || !j["label"].is_string()) {
    return InvalidArgumentError(where + ": needs a string \"label\"");
  }
  shape.label = j["label"].get<std::string>();
  if (j.contains("shape_type") && !j["shape_type"].is_null()) {
    if (!j["shape_type"].is_string()) {
      return InvalidArgumentError(where + ": \"shape_type\" must be a string");
    }
    shape.shape_type = j["shape_type"].get<std::string>();
  }
  if (j.contains("group_id") && !j["group_id"].is_null()) {
    if (!j["group_id"].is_number_integer() ||
        j["group_id"].get<int64_t>() < 0 ||
        j["group_id"].get<int64_t>() > 1000000000) {
      return InvalidArgumentError(
          where + ": \"group_id\" must be null or a non-negative integer");
    }
    shape.group_id = j["group_id"].get<int>();
  }
  if (!j.contains("points") || !j["points"].is_array()) {
    return InvalidArgumentError(where + ": needs an array \"points\"");
  }
  const json& pts = j["points"];
  for (size_t k = 0; k < pts.size(); ++k) {
    const json& p = pts[k];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() ||
        !p[1].is_number()) {
      return InvalidArgumentError(where + ": points[" + std::to_string(k) +
                                  "] is not [x, y]");
    }
    shape.points.emplace_back(p[0].get<double>(), p[1].get<double>());
  }
  return shape;
}

std::vector<cv::Point2d> PolygonOf(const LabelMeShape& shape) {
  if (shape.shape_type != "rectangle") return shape.points;
  const cv::Point2d a = shape.points[0], b = shape.points[1];
  return {a, {b.x, a.y}, b, {a.x, b.y}};
}

std::string NormalizeName(const std::string& name) {
  std::string out;
  for (char ch : name) {
    char c = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (c == '_' || c == '-' || std::isspace(static_cast<unsigned char>(c))) {
      c = ' ';
    }
    if (c == ' ' && (out.empty() || out.back() == ' ')) continue;
    out += c;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

}  // namespace

std::string CanonicalCategory(const std::string& written,
                              const std::vector<std::string>& categories) {
  const std::string name = NormalizeName(written);
  std::vector<std::string> candidates = {name};
  if (name.size() > 1 && name.back() == 's') {
    candidates.push_back(name.substr(0, name.size() - 1));
  }
  if (name.size() > 2 && name.compare(name.size() - 2, 2, "es") == 0) {
    candidates.push_back(name.substr(0, name.size() - 2));
  }
  for (const std::string& candidate : candidates) {
    for (const std::string& category : categories) {
      if (NormalizeName(category) == candidate) return category;
    }
  }
  return name;
}

Status CheckLabelMe(const LabelMeDocument& doc, const std::string& source,
                    const LabelMeExpectation& expect) {
  if (!expect.image_name.empty() &&
      FileName(doc.image_path) != FileName(expect.image_name)) {
    return InvalidArgumentError(source + ": imagePath \"" + doc.image_path +
                                "\" is not the annotated image \"" +
                                expect.image_name + "\"");
  }
  if (doc.image_width <= 0 || doc.image_height <= 0) {
    return InvalidArgumentError(source +
                                ": imageWidth and imageHeight must be > 0");
  }
  if ((expect.width > 0 && doc.image_width != expect.width) ||
      (expect.height > 0 && doc.image_height != expect.height)) {
    return InvalidArgumentError(
        source + ": image size " + std::to_string(doc.image_width) + "x" +
        std::to_string(doc.image_height) + " differs from the image's " +
        std::to_string(expect.width) + "x" + std::to_string(expect.height));
  }
  std::map<int, std::pair<std::string, size_t>> group_labels;
  for (size_t i = 0; i < doc.shapes.size(); ++i) {
    const LabelMeShape& s = doc.shapes[i];
    const std::string where = ShapeWhere(source, i);
    if (s.label.empty()) return InvalidArgumentError(where + ": empty label");
    if (s.shape_type == "polygon") {
      if (s.points.size() < 3) {
        return InvalidArgumentError(
            where + ": polygon \"" + s.label + "\" has " +
            std::to_string(s.points.size()) + " points, needs at least 3");
      }
    } else if (s.shape_type == "rectangle") {
      if (s.points.size() != 2) {
        return InvalidArgumentError(where + ": rectangle needs 2 corners");
      }
    } else {
      return InvalidArgumentError(where + ": shape_type \"" + s.shape_type +
                                  "\" is not supported (polygon, rectangle)");
    }
    for (size_t k = 0; k < s.points.size(); ++k) {
      const cv::Point2d& p = s.points[k];
      if (!(p.x >= -0.5 && p.y >= -0.5 && p.x <= doc.image_width - 0.5 &&
            p.y <= doc.image_height - 0.5)) {
        std::ostringstream msg;
        msg << where << ": points[" << k << "] = (" << p.x << ", " << p.y
            << ") is outside the " << doc.image_width << "x" << doc.image_height
            << " image";
        return InvalidArgumentError(msg.str());
      }
    }
    if (s.group_id >= 0) {
      auto [it, inserted] =
          group_labels.emplace(s.group_id, std::make_pair(s.label, i));
      if (!inserted && it->second.first != s.label) {
        return InvalidArgumentError(
            where + ": group_id " + std::to_string(s.group_id) + " is \"" +
            s.label + "\" but shapes[" + std::to_string(it->second.second) +
            "] of the same group is \"" + it->second.first + "\"");
      }
    }
  }
  return Status::Ok();
}

StatusOr<LabelMeDocument> ParseLabelMe(const std::string& text,
                                       const std::string& source,
                                       const LabelMeExpectation& expect) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for a number too large for a double.
    return InvalidArgumentError(source + ": bad JSON: " + e.what());
  }
  if (!root.is_object()) {
    return InvalidArgumentError(source + ": top level is not a JSON object");
  }
  LabelMeDocument doc;
  try {
    if (root.contains("version") && root["version"].is_string()) {
      doc.version = root["version"].get<std::string>();
    }
    if (!root.contains("imagePath") || !root["imagePath"].is_string()) {
      return InvalidArgumentError(source + ": needs a string \"imagePath\"");
    }
    doc.image_path = root["imagePath"].get<std::string>();
    for (const char* key : {"imageWidth", "imageHeight"}) {
      if (!root.contains(key) || !root[key].is_number_integer()) {
        return InvalidArgumentError(source + ": needs an integer \"" +
                                    std::string(key) + "\"");
      }
      // Checked before the conversion to int, which would wrap around.
      const bool in_range =
          root[key].is_number_unsigned()
              ? root[key].get<uint64_t>() <= kMaxImageSidePx
              : root[key].get<int64_t>() >= 1 &&
                    root[key].get<int64_t>() <= kMaxImageSidePx;
      if (!in_range) {
        return InvalidArgumentError(source + ": \"" + std::string(key) +
                                    "\" must be in 1.." +
                                    std::to_string(kMaxImageSidePx) + " px");
      }
    }
    doc.image_width = root["imageWidth"].get<int>();
    doc.image_height = root["imageHeight"].get<int>();
    if (!root.contains("shapes") || !root["shapes"].is_array()) {
      return InvalidArgumentError(source + ": needs an array \"shapes\"");
    }
    const json& shapes = root["shapes"];
    for (size_t i = 0; i < shapes.size(); ++i) {
      RIR_ASSIGN_OR_RETURN(LabelMeShape shape,
                           ShapeFromJson(shapes[i], ShapeWhere(source, i)));
      doc.shapes.push_back(std::move(shape));
    }
  } catch (const json::exception& e) {
    return InvalidArgumentError(source + ": " + e.what());
  }
  RIR_RETURN_IF_ERROR(CheckLabelMe(doc, source, expect));
  return doc;
}

StatusOr<LabelMeDocument> ReadLabelMe(const std::string& path,
                                      const LabelMeExpectation& expect) {
  RIR_ASSIGN_OR_RETURN(std::string text, ReadTextFile(path));
  return ParseLabelMe(text, path, expect);
}

std::string FormatLabelMe(const LabelMeDocument& doc) {
  json root;
  root["version"] = doc.version;
  root["flags"] = json::object();
  json shapes = json::array();
  for (const LabelMeShape& s : doc.shapes) {
    json js;
    js["label"] = s.label;
    json pts = json::array();
    for (const cv::Point2d& p : s.points) pts.push_back({p.x, p.y});
    js["points"] = pts;
    js["group_id"] = s.group_id >= 0 ? json(s.group_id) : json(nullptr);
    js["shape_type"] = s.shape_type;
    js["flags"] = json::object();
    shapes.push_back(js);
  }
  root["shapes"] = shapes;
  root["imagePath"] = doc.image_path;
  root["imageData"] = nullptr;
  root["imageHeight"] = doc.image_height;
  root["imageWidth"] = doc.image_width;
  return root.dump(2) + "\n";
}

Status WriteLabelMe(const LabelMeDocument& doc, const std::string& path) {
  RIR_RETURN_IF_ERROR(CheckLabelMe(doc, path));
  return WriteFileAtomically(path, FormatLabelMe(doc));
}

StatusOr<RasterizedLabelMe> RasterizeLabelMe(const LabelMeDocument& doc,
                                             const std::string& source) {
  RIR_RETURN_IF_ERROR(CheckLabelMe(doc, source));
  RasterizedLabelMe out;
  out.ids = cv::Mat(doc.image_height, doc.image_width, CV_32SC1, cv::Scalar(0));
  std::map<int, int32_t> group_to_local;
  int32_t next = 1;
  constexpr int kShift = 3;  // 1/8 pixel vertex precision
  for (size_t i = 0; i < doc.shapes.size(); ++i) {
    const LabelMeShape& s = doc.shapes[i];
    int32_t id = 0;
    if (s.group_id >= 0) {
      auto it = group_to_local.find(s.group_id);
      if (it == group_to_local.end()) {
        it = group_to_local.emplace(s.group_id, next++).first;
      }
      id = it->second;
    } else {
      id = next++;
    }
    out.labels[id] = s.label;
    out.shapes[id].push_back(static_cast<int>(i));
    std::vector<cv::Point> poly;
    for (const cv::Point2d& p : PolygonOf(s)) {
      poly.emplace_back(static_cast<int>(std::lround(p.x * (1 << kShift))),
                        static_cast<int>(std::lround(p.y * (1 << kShift))));
    }
    const cv::Point* pts = poly.data();
    const int n = static_cast<int>(poly.size());
    cv::fillPoly(out.ids, &pts, &n, 1, cv::Scalar(id), cv::LINE_8, kShift);
  }
  return out;
}

}  // namespace rir
