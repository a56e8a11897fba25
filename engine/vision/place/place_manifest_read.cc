// ReadPlaceManifest: place.yaml read back (place_manifest.h).

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>

#include "engine/vision/place/place_manifest.h"

namespace rir {
namespace {

namespace fs = std::filesystem;

std::string Where(const std::string& file, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return file;
  return file + ":" + std::to_string(mark.line + 1);
}

StatusOr<std::string> Scalar(const YAML::Node& map, const char* key,
                             const std::string& file, bool required) {
  const YAML::Node v = map[key];
  if (!v) {
    if (!required) return std::string();
    return InvalidArgumentError(Where(file, map) + ": missing '" + key + "'");
  }
  if (!v.IsScalar()) {
    return InvalidArgumentError(Where(file, v) + ": '" + key +
                                "' must be a scalar");
  }
  return v.as<std::string>();
}

StatusOr<PlaceEntry> ParseEntry(const YAML::Node& e, const std::string& file) {
  if (!e.IsMap()) {
    return InvalidArgumentError(Where(file, e) + ": an entry must be a map");
  }
  PlaceEntry entry;
  RIR_ASSIGN_OR_RETURN(entry.name, Scalar(e, "name", file, true));
  RIR_ASSIGN_OR_RETURN(entry.path, Scalar(e, "path", file, true));
  RIR_ASSIGN_OR_RETURN(const std::string kind, Scalar(e, "kind", file, true));
  if (kind != "file" && kind != "dir") {
    return InvalidArgumentError(
        Where(file, e["kind"]) + ": entry '" + entry.name +
        "': kind must be file or dir, not '" + kind + "'");
  }
  entry.is_dir = kind == "dir";
  RIR_ASSIGN_OR_RETURN(entry.what, Scalar(e, "what", file, false));
  RIR_ASSIGN_OR_RETURN(entry.made_by, Scalar(e, "made_by", file, false));
  if (e["count"]) {
    try {
      entry.count = e["count"].as<int64_t>();
    } catch (const YAML::Exception&) {
      return InvalidArgumentError(Where(file, e["count"]) + ": entry '" +
                                  entry.name + "': count must be an integer");
    }
  }
  const fs::path rel = fs::path(entry.path).lexically_normal();
  if (rel.empty() || rel.is_absolute() || *rel.begin() == "..") {
    return InvalidArgumentError(Where(file, e["path"]) + ": entry '" +
                                entry.name + "': path '" + entry.path +
                                "' must lie inside the place directory");
  }
  return entry;
}

}  // namespace

const PlaceEntry* PlaceManifestFile::Find(const std::string& name) const {
  for (const PlaceEntry& e : entries) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

StatusOr<std::string> PlaceManifestFile::Require(
    const std::string& name, const std::string& hint) const {
  const std::string file = dir + "/place.yaml";
  const PlaceEntry* e = Find(name);
  if (e == nullptr) {
    return NotFoundError(file + ": no entry '" + name + "'" +
                         (hint.empty() ? "" : " (" + hint + ")"));
  }
  const std::string path = dir + "/" + e->path;
  std::error_code ec;
  const bool there =
      e->is_dir ? fs::is_directory(path, ec) : fs::is_regular_file(path, ec);
  if (!there) {
    return NotFoundError(path + ": listed in " + file + " as '" + name + "' (" +
                         (e->is_dir ? "folder" : "file") + ") but missing");
  }
  return path;
}

StatusOr<PlaceManifestFile> ReadPlaceManifest(const std::string& dir) {
  const std::string file = dir + "/place.yaml";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return NotFoundError(dir + ": place directory not found");
  }
  if (!fs::is_regular_file(file, ec)) {
    return NotFoundError(file +
                         ": missing (not a place directory, or its training "
                         "run did not finish: place.yaml is written last)");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(file + ":" + std::to_string(e.mark.line + 1) +
                                ": bad YAML: " + e.msg);
  }
  if (!root.IsMap()) return InvalidArgumentError(file + ": not a YAML map");
  PlaceManifestFile out;
  out.dir = dir;
  RIR_ASSIGN_OR_RETURN(const std::string format,
                       Scalar(root, "format", file, true));
  if (format != "rir.place") {
    return InvalidArgumentError(Where(file, root["format"]) + ": format '" +
                                format + "', expected rir.place");
  }
  try {
    out.format_version = root["format_version"].as<int>();
  } catch (const YAML::Exception&) {
    return InvalidArgumentError(file +
                                ": format_version missing or not an integer");
  }
  if (out.format_version < 1 || out.format_version > kPlaceFormatVersion) {
    return InvalidArgumentError(Where(file, root["format_version"]) +
                                ": format_version " +
                                std::to_string(out.format_version) +
                                " is not supported (this rir "
                                "reads 1.." +
                                std::to_string(kPlaceFormatVersion) + ")");
  }
  RIR_ASSIGN_OR_RETURN(out.made_by, Scalar(root, "made_by", file, false));
  RIR_ASSIGN_OR_RETURN(out.sequence, Scalar(root, "sequence", file, false));
  if (const YAML::Node f = root["frames"]) {
    try {
      out.frames.count = f["count"].as<int64_t>();
      out.frames.first = f["first"].as<int64_t>();
      out.frames.last = f["last"].as<int64_t>();
    } catch (const YAML::Exception&) {
      return InvalidArgumentError(
          Where(file, f) + ": 'frames' must be {count, first, last} integers");
    }
    if (out.frames.count < 0) {
      return InvalidArgumentError(Where(file, f) +
                                  ": frames.count must not be negative");
    }
  }
  const YAML::Node entries = root["entries"];
  if (!entries || !entries.IsSequence()) {
    return InvalidArgumentError(file + ": 'entries' missing or not a list");
  }
  std::set<std::string> names;
  for (const YAML::Node& e : entries) {
    RIR_ASSIGN_OR_RETURN(PlaceEntry entry, ParseEntry(e, file));
    if (!names.insert(entry.name).second) {
      return InvalidArgumentError(Where(file, e) + ": entry '" + entry.name +
                                  "' listed twice");
    }
    out.entries.push_back(std::move(entry));
  }
  return out;
}

}  // namespace rir
