#include "engine/vision/labels/annotation_types.h"

#include <yaml-cpp/yaml.h>

#include <cstdio>

#include "engine/runtime/report.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/labelme.h"
#include "engine/vision/io/vision_types_codec.h"

namespace rir {

std::string ImageKeyName(const ImageKey& key,
                         const std::vector<std::string>& camera_names) {
  char tick[32];
  std::snprintf(tick, sizeof(tick), "%06lld", static_cast<long long>(key.tick));
  const std::string camera =
      key.camera >= 0 && key.camera < static_cast<int>(camera_names.size())
          ? camera_names[key.camera]
          : "cam" + std::to_string(key.camera);
  return camera + "/" + tick;
}

Status WriteLabelMapSet(const LabelMapSet& set, const std::string& dir) {
  for (const auto& [key, ids] : set.ids) {
    const std::string path =
        dir + "/labels/" + ImageKeyName(key, set.camera_names) + ".png";
    RIR_RETURN_IF_ERROR(WriteLabelImage(path, ids));
  }
  return WriteInstanceTable(set.instances, dir + "/instances.yaml");
}

Status WriteLocalToGlobal(const InstanceAssociation& association,
                          const std::string& path) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "images" << YAML::Value
      << YAML::BeginSeq;
  for (const auto& [key, map] : association.local_to_global) {
    const std::string name = ImageKeyName(key, association.camera_names);
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "camera" << YAML::Value
        << name.substr(0, name.find('/')) << YAML::Key << "tick" << YAML::Value
        << key.tick << YAML::Key << "local_to_global" << YAML::Value
        << YAML::BeginMap;
    for (const auto& [local, global] : map) {
      out << YAML::Key << local << YAML::Value << global;
    }
    out << YAML::EndMap << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return WriteFileAtomically(path, std::string(out.c_str()) + "\n");
}

Status RegisterAnnotationTypes(TypeRegistry& registry) {
  TypeInfo association;
  association.key = TypeKey<InstanceAssociation>();
  association.human_name = "association of annotated polygons to instances";
  association.save = [](const Packet& packet, const std::string& path) {
    StatusOr<const InstanceAssociation*> a = packet.Get<InstanceAssociation>();
    if (!a.ok()) return a.status();
    return WriteLocalToGlobal(**a, path);
  };
  SetVisionTypeCodec(&association);
  RIR_RETURN_IF_ERROR(registry.Register(association));

  TypeInfo selection;
  selection.key = TypeKey<ImageSelection>();
  selection.human_name = "images selected for annotation, with coverage";
  SetVisionTypeCodec(&selection);
  RIR_RETURN_IF_ERROR(registry.Register(selection));

  TypeInfo labels;
  labels.key = TypeKey<LabelMapSet>();
  labels.human_name = "label maps of many images with their instance table";
  labels.save = [](const Packet& packet, const std::string& path) {
    StatusOr<const LabelMapSet*> set = packet.Get<LabelMapSet>();
    if (!set.ok()) return set.status();
    return WriteLabelMapSet(**set, path);
  };
  SetVisionTypeCodec(&labels);
  RIR_RETURN_IF_ERROR(registry.Register(labels));

  TypeInfo annotations;
  annotations.key = TypeKey<AnnotationSet>();
  annotations.human_name = "LabelMe annotations of images, with categories";
  SetVisionTypeCodec(&annotations);
  return registry.Register(annotations);
}

}  // namespace rir
