#include "engine/vision/io/instance_io.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "engine/runtime/report.h"
#include "engine/runtime/yaml_error.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/trajectory_io.h"

namespace rir {

cv::Vec3b DefaultInstanceColor(int32_t id) {
  // Successive ids land far apart on the hue circle.
  const double hue = std::fmod(id * 0.618033988749895, 1.0) * 180.0;
  cv::Mat hsv(1, 1, CV_8UC3,
              cv::Scalar(hue, 200 + (id * 37) % 56, 180 + (id * 53) % 76));
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr.at<cv::Vec3b>(0, 0);
}

StatusOr<InstanceTable> ParseInstanceTable(const std::string& text,
                                           const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(source + ":" + std::to_string(e.mark.line + 1) +
                                ": not valid YAML: " + YamlErrorText(e));
  }
  const YAML::Node list = root.IsMap() ? root["instances"] : YAML::Node();
  if (!list || !(list.IsSequence() || list.IsNull())) {
    return InvalidArgumentError(source + ": expected 'instances:' with a list");
  }
  InstanceTable table;
  if (list.IsNull()) return table;
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node item = list[i];
    const std::string where =
        YamlWhere(source, item) + "instances[" + std::to_string(i) + "]";
    if (!item.IsMap())
      return InvalidArgumentError(where + " must be a mapping");
    InstanceInfo info;
    try {
      if (!item["id"]) return InvalidArgumentError(where + ".id is missing");
      const int64_t id = item["id"].as<int64_t>();
      if (id < 1 || id > 65535) {
        return InvalidArgumentError(where + ".id = " + std::to_string(id) +
                                    " must be in 1..65535 (0 = no label)");
      }
      info.id = static_cast<int32_t>(id);
      if (!item["category"] || !item["category"].IsScalar()) {
        return InvalidArgumentError(where + ".category is missing");
      }
      info.category = item["category"].Scalar();
      info.movable = item["movable"] ? item["movable"].as<bool>() : true;
      if (item["status"]) {
        info.status = item["status"].as<std::string>();
        if (info.status != "static" && info.status != "moved" &&
            info.status != "removed" && info.status != "new") {
          return InvalidArgumentError(where + ".status = '" + info.status +
                                      "' must be static, moved, removed or "
                                      "new");
        }
      }
      info.color_bgr = DefaultInstanceColor(info.id);
      if (const YAML::Node c = item["color_bgr"]) {
        if (!c.IsSequence() || c.size() != 3) {
          return InvalidArgumentError(where +
                                      ".color_bgr must be [b, g, r] in 0..255");
        }
        for (int k = 0; k < 3; ++k) {
          const int v = c[k].as<int>();
          if (v < 0 || v > 255) {
            return InvalidArgumentError(where +
                                        ".color_bgr values must be "
                                        "in 0..255");
          }
          info.color_bgr[k] = static_cast<uchar>(v);
        }
      }
    } catch (const YAML::Exception& e) {
      return InvalidArgumentError(where + ": bad value: " + e.msg);
    }
    if (!table.instances.emplace(info.id, info).second) {
      return InvalidArgumentError(where + ": duplicate id " +
                                  std::to_string(info.id));
    }
  }
  return table;
}

StatusOr<InstanceTable> ReadInstanceTable(const std::string& path) {
  RIR_ASSIGN_OR_RETURN(std::string text, ReadTextFile(path));
  return ParseInstanceTable(text, path);
}

std::string FormatInstanceTable(const InstanceTable& table) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "instances" << YAML::Value
      << YAML::BeginSeq;
  for (const auto& [id, info] : table.instances) {
    out << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << id;
    out << YAML::Key << "category" << YAML::Value << info.category;
    out << YAML::Key << "movable" << YAML::Value << info.movable;
    if (!info.status.empty()) {
      out << YAML::Key << "status" << YAML::Value << info.status;
    }
    out << YAML::Key << "color_bgr" << YAML::Value << YAML::Flow
        << YAML::BeginSeq << static_cast<int>(info.color_bgr[0])
        << static_cast<int>(info.color_bgr[1])
        << static_cast<int>(info.color_bgr[2]) << YAML::EndSeq;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Status WriteInstanceTable(const InstanceTable& table, const std::string& path) {
  for (const auto& [id, info] : table.instances) {
    if (id < 1 || id > 65535 || info.id != id) {
      return InvalidArgumentError(path + ": instance id " + std::to_string(id) +
                                  " must be in 1..65535 and match its entry");
    }
  }
  return WriteFileAtomically(path, FormatInstanceTable(table));
}

}  // namespace rir
