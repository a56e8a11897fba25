#include "engine/vision/place/place_manifest.h"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <filesystem>

#include "engine/runtime/report.h"

namespace rir {

const char* const kLabelsWhat =
    "propagated label maps: labels/<camera>/NNNNNN.png, 16-bit global "
    "instance ids of instances.yaml, 0 = no label, NNNNNN = tick";
const char* const kInstancesWhat =
    "instance table (design §5): global id, category, movable, colour";

Status WritePlaceManifest(const std::string& dir, const std::string& made_by,
                          const std::string& sequence,
                          const std::vector<PlaceEntry>& entries,
                          const PlaceFrames& frames) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "rir.place";
  out << YAML::Key << "format_version" << YAML::Value << kPlaceFormatVersion;
  out << YAML::Key << "made_by" << YAML::Value << made_by;
  if (!sequence.empty()) {
    std::error_code ec;
    const std::filesystem::path abs = std::filesystem::absolute(sequence, ec);
    out << YAML::Key << "sequence" << YAML::Value
        << (ec ? sequence : abs.lexically_normal().string());
  }
  if (frames.recorded()) {
    out << YAML::Key << "frames" << YAML::Value << YAML::Flow << YAML::BeginMap
        << YAML::Key << "count" << YAML::Value << frames.count << YAML::Key
        << "first" << YAML::Value << frames.first << YAML::Key << "last"
        << YAML::Value << frames.last << YAML::EndMap;
  }
  out << YAML::Key << "entries" << YAML::Value << YAML::BeginSeq;
  for (const PlaceEntry& e : entries) {
    out << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << e.name;
    out << YAML::Key << "path" << YAML::Value << e.path;
    out << YAML::Key << "kind" << YAML::Value << (e.is_dir ? "dir" : "file");
    out << YAML::Key << "what" << YAML::Value << e.what;
    out << YAML::Key << "made_by" << YAML::Value << e.made_by;
    if (e.count >= 0) out << YAML::Key << "count" << YAML::Value << e.count;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  if (!out.good()) {
    return InternalError("place.yaml: " + out.GetLastError());
  }
  return WriteFileAtomically(dir + "/place.yaml",
                             std::string(out.c_str()) + "\n");
}

namespace fs = std::filesystem;

Status RemovePlaceManifest(const std::string& dir) {
  const fs::path manifest = fs::path(dir) / "place.yaml";
  std::error_code ec;
  fs::remove(manifest, ec);
  if (ec) {
    return InternalError("cannot remove " + manifest.string() +
                         " before rewriting the place: " + ec.message());
  }
  return Status::Ok();
}

std::string NormalPath(const std::string& path) {
  return fs::path(path).lexically_normal().string();
}

bool IsNumberedFileName(const std::string& name, const std::string& ext) {
  if (name.size() != 6 + ext.size() || name.compare(6, ext.size(), ext) != 0) {
    return false;
  }
  for (int i = 0; i < 6; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(name[i]))) return false;
  }
  return true;
}

StatusOr<int64_t> RemoveStaleNumbered(const std::string& folder,
                                      const std::vector<std::string>& cameras,
                                      const std::string& ext,
                                      const std::set<std::string>& written) {
  std::vector<fs::path> stale;
  for (const std::string& cam : cameras) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(folder + "/" + cam, ec)) {
      const fs::path& f = entry.path();
      if (entry.is_regular_file() &&
          IsNumberedFileName(f.filename().string(), ext) &&
          !written.count(f.lexically_normal().string())) {
        stale.push_back(f);
      }
    }
  }
  for (const fs::path& f : stale) {
    std::error_code ec;
    if (!fs::remove(f, ec) || ec) {
      return InternalError("cannot remove " + f.string() +
                           " (of an earlier run): " + ec.message());
    }
  }
  return static_cast<int64_t>(stale.size());
}

Status RefuseRigSequence(const std::string& dir, const std::string& param) {
  for (const char* mark : {"frames.txt", "rig.yaml"}) {
    if (fs::exists(fs::path(dir) / mark)) {
      return InvalidArgumentError(
          "param " + param + ": " + dir + " holds " + mark +
          ", so it is a rig sequence; its labels/ are ground truth and "
          "would be overwritten. Write to another folder");
    }
  }
  return Status::Ok();
}

}  // namespace rir
