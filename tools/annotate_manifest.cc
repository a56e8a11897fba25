// tasks.json reading, selection files and the --frames option.

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "tools/annotate_bundle.h"

namespace rir::annotate {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

bool ParseTick(const std::string& text, int64_t* tick) {
  if (text.empty() || text.size() > 12) return false;
  for (char c : text) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  *tick = std::stoll(text);
  return true;
}

std::string Trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// "cam0 12", "cam0:12", "cam0/000012"; false when it is none of them.
bool ParseViewText(const std::string& line, View* view) {
  size_t sep = line.find_first_of(" \t:/");
  if (sep == std::string::npos || sep == 0) return false;
  view->camera = line.substr(0, sep);
  std::string rest = Trim(line.substr(sep + 1));
  return ParseTick(rest, &view->tick);
}

}  // namespace

StatusOr<std::vector<View>> ParseSelectedViews(const std::string& text,
                                               const std::string& source) {
  std::vector<View> views;
  const bool yaml_like = text.find("views:") != std::string::npos ||
                         text.find("images:") != std::string::npos ||
                         text.find("camera:") != std::string::npos;
  if (yaml_like) {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      return InvalidArgumentError(source + ":" +
                                  std::to_string(e.mark.line + 1) +
                                  ": bad YAML: " + e.msg);
    }
    YAML::Node list = root;
    if (root.IsMap()) list = root["views"] ? root["views"] : root["images"];
    if (!list || !list.IsSequence()) {
      return InvalidArgumentError(
          source +
          ": expected a list `views: [{camera: cam0, tick: 12}, ...]` "
          "or `images: [{image: cam0/000012}, ...]`");
    }
    for (size_t i = 0; i < list.size(); ++i) {
      const YAML::Node& v = list[i];
      const std::string where = source + ":" +
                                std::to_string(v.Mark().line + 1) + ": [" +
                                std::to_string(i) + "]";
      View view;
      if (v.IsMap() && v["image"] && v["image"].IsScalar()) {
        // annotation/WriteResults' selection.yaml: "image: cam0/000012".
        if (!ParseViewText(v["image"].as<std::string>(), &view)) {
          return InvalidArgumentError(where + ": image '" +
                                      v["image"].as<std::string>() +
                                      "' is not camera/NNNNNN");
        }
      } else if (v.IsMap() && v["camera"] && v["tick"] &&
                 v["camera"].IsScalar() && v["tick"].IsScalar()) {
        view.camera = v["camera"].as<std::string>();
        if (!ParseTick(v["tick"].as<std::string>(), &view.tick)) {
          return InvalidArgumentError(where + ": tick '" +
                                      v["tick"].as<std::string>() +
                                      "' is not a non-negative integer");
        }
      } else {
        return InvalidArgumentError(where +
                                    ": needs `camera` and `tick`, or `image`");
      }
      views.push_back(view);
    }
  } else {
    std::istringstream in(text);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      line = Trim(line.substr(0, line.find('#')));
      if (line.empty()) continue;
      View view;
      if (!ParseViewText(line, &view)) {
        return InvalidArgumentError(
            source + ":" + std::to_string(n) + ": '" + line +
            "' is not a view; expected 'camera tick' (e.g. 'cam0 12')");
      }
      views.push_back(view);
    }
  }
  if (views.empty()) return InvalidArgumentError(source + ": lists no views");
  return views;
}

StatusOr<std::vector<View>> ParseFramesOption(const std::string& text) {
  std::vector<View> views;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    item = Trim(item);
    View view;
    if (!ParseViewText(item, &view)) {
      return InvalidArgumentError("--frames: '" + item +
                                  "' is not camera:tick (e.g. cam0:12)");
    }
    views.push_back(view);
  }
  if (views.empty()) return InvalidArgumentError("--frames: no views given");
  return views;
}

StatusOr<Bundle> ReadBundle(const std::string& dir) {
  return ReadAnnotationBundle(dir);
}

bool IsValidTaskId(const std::string& id) {
  return IsValidAnnotationTaskId(id);
}

}  // namespace rir::annotate
