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

// A manifest path must stay inside the bundle: relative, no "..", no
// backslashes (a Windows-made bundle would otherwise escape on POSIX).
bool IsSafeRelativePath(const std::string& p) {
  if (p.empty() || p[0] == '/' || p.find('\\') != std::string::npos ||
      p.find('\0') != std::string::npos) {
    return false;
  }
  for (const auto& part : fs::path(p)) {
    if (part == "..") return false;
  }
  return true;
}

}  // namespace

bool IsValidTaskId(const std::string& id) {
  if (id.empty() || id.size() > 128 || id == "." || id == "..") return false;
  for (char c : id) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' &&
        c != '.') {
      return false;
    }
  }
  return id.find("..") == std::string::npos;
}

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
  std::error_code ec;
  const fs::path root = fs::canonical(dir, ec);
  if (ec) return NotFoundError(dir + ": bundle folder not found");
  const std::string manifest = (root / "tasks.json").string();
  std::ifstream in(manifest, std::ios::binary);
  if (!in) return NotFoundError(manifest + ": not found (not a task bundle)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    return InvalidArgumentError(manifest + ": bad JSON: " + e.what());
  }
  if (!j.is_object() || j.value("format", "") != "rir.annotation_bundle" ||
      !j.contains("tasks") || !j["tasks"].is_array()) {
    return InvalidArgumentError(
        manifest +
        ": not a rir.annotation_bundle manifest (needs \"format\" "
        "and a \"tasks\" array)");
  }
  if (j.value("version", 0) != 1) {
    return InvalidArgumentError(manifest + ": unsupported version " +
                                j.value("version", json(0)).dump() +
                                " (this rir reads version 1)");
  }
  Bundle b;
  b.dir = root.string();
  b.source = j.value("source", "");
  b.source_format = j.value("source_format", "");
  b.selection = j.value("selection", "");
  try {
    b.cameras = j.value("cameras", std::vector<std::string>{});
    b.categories = j.value("categories", std::vector<std::string>{});
  } catch (const json::exception& e) {
    return InvalidArgumentError(manifest +
                                ": \"cameras\"/\"categories\" must be lists "
                                "of strings");
  }
  std::set<std::string> ids;
  for (size_t i = 0; i < j["tasks"].size(); ++i) {
    const json& t = j["tasks"][i];
    const std::string where = manifest + ": tasks[" + std::to_string(i) + "]";
    Task task;
    try {
      task.id = t.at("id").get<std::string>();
      task.camera = t.value("camera", "");
      task.tick = t.value("tick", int64_t{0});
      task.width = t.at("width").get<int>();
      task.height = t.at("height").get<int>();
      task.image = t.at("image").get<std::string>();
      task.annotation = t.at("annotation").get<std::string>();
    } catch (const json::exception& e) {
      return InvalidArgumentError(where +
                                  ": needs id, width, height, image "
                                  "and annotation (" +
                                  std::string(e.what()) + ")");
    }
    if (!IsValidTaskId(task.id)) {
      return InvalidArgumentError(where + ": id '" + task.id +
                                  "' may only use A-Z a-z 0-9 _ - .");
    }
    if (!ids.insert(task.id).second) {
      return InvalidArgumentError(where + ": duplicate id '" + task.id + "'");
    }
    if (!IsSafeRelativePath(task.image) ||
        !IsSafeRelativePath(task.annotation)) {
      return InvalidArgumentError(where +
                                  ": image/annotation must be relative paths "
                                  "inside the bundle (no '..', not absolute)");
    }
    if (task.width <= 0 || task.height <= 0) {
      return InvalidArgumentError(where + ": width and height must be > 0");
    }
    b.tasks.push_back(task);
  }
  return b;
}

}  // namespace rir::annotate
