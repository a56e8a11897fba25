#include "plugins/annotation/place_manifest.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "engine/runtime/report.h"

namespace rir::annotation {

Status WritePlaceManifest(const std::string& dir, const std::string& made_by,
                          const std::string& sequence,
                          const std::vector<PlaceEntry>& entries) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "rir.place";
  out << YAML::Key << "format_version" << YAML::Value << 1;
  out << YAML::Key << "made_by" << YAML::Value << made_by;
  if (!sequence.empty()) {
    std::error_code ec;
    const std::filesystem::path abs = std::filesystem::absolute(sequence, ec);
    out << YAML::Key << "sequence" << YAML::Value
        << (ec ? sequence : abs.lexically_normal().string());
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

}  // namespace rir::annotation
