// `rir annotate export`: place -> task bundle (annotate_bundle.h).

#include "tools/annotate_bundle.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "engine/runtime/report.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"

namespace rir::annotate {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool IsDataset(const std::string& path) {
  return DetectDatasetFormat(path).ok();
}

// Category list: explicit option (file or comma list), categories.txt of
// the place, then the instance table of the source or the place.
StatusOr<std::vector<std::string>> LoadCategories(const ExportOptions& options,
                                                  const std::string& place_dir,
                                                  const DatasetReader& reader) {
  std::vector<std::string> names;
  auto add_lines = [&](const std::string& text, char sep) {
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, sep)) {
      item = item.substr(0, item.find('#'));
      size_t b = item.find_first_not_of(" \t\r");
      if (b == std::string::npos) continue;
      item = item.substr(b, item.find_last_not_of(" \t\r") - b + 1);
      names.push_back(item);
    }
  };
  const std::string place_list = place_dir + "/categories.txt";
  if (!options.categories.empty()) {
    if (fs::is_regular_file(options.categories)) {
      add_lines(ReadText(options.categories), '\n');
    } else if (options.categories.find('/') != std::string::npos) {
      return NotFoundError("--categories: file " + options.categories +
                           " not found");
    } else {
      add_lines(options.categories, ',');
    }
  } else if (fs::is_regular_file(place_list)) {
    add_lines(ReadText(place_list), '\n');
  } else {
    std::optional<InstanceTable> table = reader.instances();
    const std::string place_table = place_dir + "/instances.yaml";
    if (!table && fs::is_regular_file(place_table)) {
      RIR_ASSIGN_OR_RETURN(table, ReadInstanceTable(place_table));
    }
    if (table) {
      for (const auto& [id, info] : table->instances) {
        if (!info.category.empty()) names.push_back(info.category);
      }
      std::sort(names.begin(), names.end());
    }
  }
  std::vector<std::string> unique;
  std::set<std::string> seen;
  for (const std::string& n : names) {
    if (seen.insert(n).second) unique.push_back(n);
  }
  return unique;
}

// Which views, and a note of where they came from (for the manifest).
StatusOr<std::vector<View>> ChooseViews(const ExportOptions& options,
                                        const std::string& place_dir,
                                        const DatasetReader& reader,
                                        std::string* selection) {
  if (!options.frames.empty()) {
    *selection = "--frames " + options.frames;
    return ParseFramesOption(options.frames);
  }
  int64_t stride = options.stride;
  if (stride <= 0) {
    for (const char* name :
         {"selected_views.txt", "selected_views.yaml", "selection.yaml"}) {
      const std::string path = place_dir + "/" + name;
      if (!fs::is_regular_file(path)) continue;
      *selection = name;
      return ParseSelectedViews(ReadText(path), path);
    }
    stride = kDefaultStride;
  }
  *selection = "--stride " + std::to_string(stride);
  std::vector<View> views;
  for (int64_t t = 0; t < reader.num_frames(); t += stride) {
    for (const Camera& cam : reader.rig().cameras) {
      views.push_back({cam.name, t});
    }
  }
  return views;
}

std::string TaskId(const View& v) { return AnnotationTaskId(v.camera, v.tick); }

}  // namespace

StatusOr<std::string> ResolvePlace(const std::string& place) {
  std::error_code ec;
  if (!fs::is_directory(place, ec)) {
    return NotFoundError(place + ": place folder not found");
  }
  if (IsDataset(place)) return place;
  const std::string manifest = place + "/place.yaml";
  if (fs::is_regular_file(manifest)) {
    try {
      YAML::Node root = YAML::LoadFile(manifest);
      for (const char* key : {"sequence", "training_sequence"}) {
        if (!root[key] || !root[key].IsScalar()) continue;
        fs::path p = root[key].as<std::string>();
        if (p.is_relative()) p = fs::path(place) / p;
        if (!IsDataset(p.string())) {
          return InvalidArgumentError(manifest + ": " + key + ": " +
                                      p.string() + " is not a dataset folder");
        }
        return p.string();
      }
    } catch (const YAML::Exception& e) {
      return InvalidArgumentError(manifest + ":" +
                                  std::to_string(e.mark.line + 1) +
                                  ": bad YAML: " + e.msg);
    }
  }
  for (const char* sub : {"train", "training", "sequence", "frames"}) {
    const std::string p = place + "/" + sub;
    if (IsDataset(p)) return p;
  }
  return InvalidArgumentError(
      place +
      ": neither a dataset folder (rig sequence, TUM, 7-Scenes, APC, ICL) nor "
      "a place directory (looked for place.yaml `sequence:` and the "
      "subfolders train/, training/, sequence/, frames/)");
}

std::string EmptyLabelMe(const Task& task) {
  json doc = {{"version", "5.2.1"},
              {"flags", json::object()},
              {"shapes", json::array()},
              {"imagePath", fs::path(task.image).filename().string()},
              {"imageData", nullptr},
              {"imageHeight", task.height},
              {"imageWidth", task.width}};
  return doc.dump(2) + "\n";
}

StatusOr<Bundle> ExportBundle(const ExportOptions& options) {
  RIR_ASSIGN_OR_RETURN(const std::string source, ResolvePlace(options.place));
  RIR_ASSIGN_OR_RETURN(std::unique_ptr<DatasetReader> reader,
                       OpenDataset(source, {}));
  const std::string out =
      options.out.empty() ? options.place + "/annotation_bundle" : options.out;
  if (fs::exists(out + "/tasks.json") && !options.overwrite) {
    return AlreadyExistsError(
        out +
        ": already holds a bundle (tasks.json); pass "
        "--overwrite to refresh it (annotations are kept)");
  }
  Bundle b;
  b.source = fs::absolute(source).lexically_normal().string();
  b.source_format = reader->format();
  for (const Camera& c : reader->rig().cameras) b.cameras.push_back(c.name);
  RIR_ASSIGN_OR_RETURN(b.categories,
                       LoadCategories(options, options.place, *reader));
  RIR_ASSIGN_OR_RETURN(
      std::vector<View> views,
      ChooseViews(options, options.place, *reader, &b.selection));

  // Check every view before writing anything, then read each tick once.
  std::map<int64_t, std::vector<int>> by_tick;  // tick -> view indices
  std::set<std::string> ids;
  for (size_t i = 0; i < views.size(); ++i) {
    View& v = views[i];
    // A camera given by its rig index (selection.yaml's "camera: 1").
    const auto& cams = reader->rig().cameras;
    if (reader->rig().FindCamera(v.camera) < 0 && !v.camera.empty() &&
        v.camera.size() < 6 &&
        v.camera.find_first_not_of("0123456789") == std::string::npos &&
        std::stoul(v.camera) < cams.size()) {
      v.camera = cams[std::stoul(v.camera)].name;
    }
    const std::string where =
        b.selection + ": view " + v.camera + ":" + std::to_string(v.tick);
    if (reader->rig().FindCamera(v.camera) < 0) {
      return InvalidArgumentError(where + ": no camera '" + v.camera + "' in " +
                                  source);
    }
    if (v.tick < 0 || v.tick >= reader->num_frames()) {
      return OutOfRangeError(where + ": tick outside [0, " +
                             std::to_string(reader->num_frames() - 1) +
                             "] of " + source);
    }
    if (!ids.insert(TaskId(v)).second) continue;  // listed twice
    by_tick[v.tick].push_back(static_cast<int>(i));
  }
  std::map<std::string, Task> tasks;
  for (const auto& [tick, indices] : by_tick) {
    RIR_ASSIGN_OR_RETURN(RigFrame frame, reader->ReadFrame(tick));
    for (int i : indices) {
      const View& v = views[i];
      const cv::Mat& color =
          frame.images[reader->rig().FindCamera(v.camera)].color;
      const Task t =
          MakeAnnotationTask(v.camera, v.tick, color.cols, color.rows);
      RIR_RETURN_IF_ERROR(WriteColorImage(out + "/" + t.image, color));
      const std::string json_path = out + "/" + t.annotation;
      if (!fs::exists(json_path)) {
        RIR_RETURN_IF_ERROR(WriteFileAtomically(json_path, EmptyLabelMe(t)));
      }
      tasks[t.id] = t;
    }
  }
  // Tasks in the order given (pick order of the view selection).
  for (const View& v : views) {
    auto it = tasks.find(TaskId(v));
    if (it != tasks.end()) {
      b.tasks.push_back(it->second);
      tasks.erase(it);
    }
  }
  std::string cats;
  for (const std::string& c : b.categories) cats += c + "\n";
  RIR_RETURN_IF_ERROR(WriteFileAtomically(out + "/categories.txt", cats));
  RIR_RETURN_IF_ERROR(
      WriteFileAtomically(out + "/tasks.json", FormatAnnotationBundle(b)));
  return ReadBundle(out);
}

}  // namespace rir::annotate
