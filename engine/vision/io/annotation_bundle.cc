#include "engine/vision/io/annotation_bundle.h"

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

namespace rir {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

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

bool IsValidAnnotationTaskId(const std::string& id) {
  if (id.empty() || id.size() > 128 || id == "." || id == "..") return false;
  for (char c : id) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' &&
        c != '.') {
      return false;
    }
  }
  return id.find("..") == std::string::npos;
}

std::string AnnotationTaskId(const std::string& camera, int64_t tick) {
  char digits[32];
  std::snprintf(digits, sizeof(digits), "%06lld", static_cast<long long>(tick));
  return camera + "_" + digits;
}

AnnotationTask MakeAnnotationTask(const std::string& camera, int64_t tick,
                                  int width, int height) {
  AnnotationTask t;
  t.id = AnnotationTaskId(camera, tick);
  t.camera = camera;
  t.tick = tick;
  t.width = width;
  t.height = height;
  t.image = "tasks/" + t.id + ".png";
  t.annotation = "tasks/" + t.id + ".json";
  return t;
}

std::string FormatAnnotationBundle(const AnnotationBundle& b) {
  using nlohmann::json;
  json tasks = json::array();
  for (const AnnotationTask& t : b.tasks) {
    tasks.push_back({{"id", t.id},
                     {"camera", t.camera},
                     {"tick", t.tick},
                     {"width", t.width},
                     {"height", t.height},
                     {"image", t.image},
                     {"annotation", t.annotation}});
  }
  const json doc = {{"format", kAnnotationBundleFormat},
                    {"version", kAnnotationBundleVersion},
                    {"source", b.source},
                    {"source_format", b.source_format},
                    {"selection", b.selection},
                    {"cameras", b.cameras},
                    {"categories", b.categories},
                    {"tasks", tasks}};
  return doc.dump(2) + "\n";
}

StatusOr<AnnotationBundle> ReadAnnotationBundle(const std::string& dir) {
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
  if (!j.is_object() || j.value("format", "") != kAnnotationBundleFormat ||
      !j.contains("tasks") || !j["tasks"].is_array()) {
    return InvalidArgumentError(
        manifest +
        ": not a rir.annotation_bundle manifest (needs \"format\" "
        "and a \"tasks\" array)");
  }
  if (j.value("version", 0) != kAnnotationBundleVersion) {
    return InvalidArgumentError(manifest + ": unsupported version " +
                                j.value("version", json(0)).dump() +
                                " (this rir reads version 1)");
  }
  AnnotationBundle b;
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
    AnnotationTask task;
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
    if (!IsValidAnnotationTaskId(task.id)) {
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

}  // namespace rir
