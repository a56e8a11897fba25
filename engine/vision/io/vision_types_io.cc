#include "engine/vision/io/vision_types_io.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "engine/runtime/report.h"
#include "engine/runtime/yaml_error.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/trajectory_io.h"
#include "engine/vision/types.h"
#include "engine/vision/io/vision_types_codec.h"

namespace rir {
namespace {
namespace fs = std::filesystem;

constexpr double kDepthScale = 1000.0;

StatusOr<YAML::Node> LoadYamlFile(const std::string& path) {
  RIR_ASSIGN_OR_RETURN(std::string text, ReadTextFile(path));
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(path + ":" + std::to_string(e.mark.line + 1) +
                                ": not valid YAML: " + YamlErrorText(e));
  }
}

Status WriteYaml(const std::string& path, const YAML::Emitter& out) {
  return WriteFileAtomically(path, std::string(out.c_str()) + "\n");
}

template <typename T>
using SaveFn = std::function<Status(const T&, const std::string&)>;
template <typename T>
using LoadFn = std::function<StatusOr<T>(const std::string&)>;

template <typename T>
TypeInfo MakeInfo(const std::string& human_name, SaveFn<T> save,
                  LoadFn<T> load) {
  TypeInfo info;
  info.key = TypeKey<T>();
  info.human_name = human_name;
  info.save = [save](const Packet& packet, const std::string& path) {
    StatusOr<const T*> value = packet.Get<T>();
    if (!value.ok()) return value.status().WithContext("save " + path);
    return save(**value, path);
  };
  info.load = [load](const std::string& path) -> StatusOr<Packet> {
    StatusOr<T> value = load(path);
    if (!value.ok()) return value.status();
    return Packet::Make<T>(std::move(value).value());
  };
  return info;
}

Status SaveRgbd(const RgbdImage& image, const std::string& dir,
                const std::string& suffix) {
  RIR_RETURN_IF_ERROR(WriteColorImage(dir + "/color" + suffix, image.color));
  return WriteDepthImage(dir + "/depth" + suffix, image.depth, kDepthScale);
}

StatusOr<RgbdImage> LoadRgbd(const std::string& dir, const std::string& suffix,
                             int camera_index) {
  RgbdImage image;
  image.camera_index = camera_index;
  RIR_ASSIGN_OR_RETURN(image.color, ReadColorImage(dir + "/color" + suffix));
  RIR_ASSIGN_OR_RETURN(
      image.depth,
      ReadDepthImage(dir + "/depth" + suffix, kDepthScale,
                     ImageSize{image.color.cols, image.color.rows}));
  return image;
}

Status SaveRigFrame(const RigFrame& frame, const std::string& dir) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "tick" << YAML::Value << frame.tick;
  out << YAML::Key << "timestamp_s" << YAML::Value << frame.timestamp_s;
  out << YAML::Key << "cameras" << YAML::Value << frame.images.size();
  if (frame.world_from_base) {
    out << YAML::Key << "world_from_base" << YAML::Value;
    Rigid3dToYaml(*frame.world_from_base, out);
  }
  out << YAML::Key << "world_from_camera" << YAML::Value << YAML::BeginSeq;
  for (size_t i = 0; i < frame.images.size(); ++i) {
    if (i < frame.world_from_camera.size() && frame.world_from_camera[i]) {
      Rigid3dToYaml(*frame.world_from_camera[i], out);
    } else {
      out << YAML::Null;
    }
  }
  out << YAML::EndSeq << YAML::EndMap;
  for (size_t i = 0; i < frame.images.size(); ++i) {
    const std::string suffix = "_" + std::to_string(i) + ".png";
    RIR_RETURN_IF_ERROR(SaveRgbd(frame.images[i], dir, suffix));
    if (i < frame.labels.size() && frame.labels[i]) {
      RIR_RETURN_IF_ERROR(
          WriteLabelImage(dir + "/labels" + suffix, frame.labels[i]->ids));
    }
  }
  // frame.yaml last: its presence marks a complete frame folder.
  return WriteYaml(dir + "/frame.yaml", out);
}

StatusOr<RigFrame> LoadRigFrame(const std::string& dir) {
  const std::string file = dir + "/frame.yaml";
  RIR_ASSIGN_OR_RETURN(YAML::Node root, LoadYamlFile(file));
  RigFrame frame;
  try {
    frame.tick = root["tick"].as<int64_t>();
    frame.timestamp_s = root["timestamp_s"].as<double>();
    const int cameras = root["cameras"].as<int>();
    if (root["world_from_base"]) {
      RIR_ASSIGN_OR_RETURN(
          frame.world_from_base,
          Rigid3dFromYaml(root["world_from_base"], file + ": world_from_base"));
    }
    const YAML::Node poses = root["world_from_camera"];
    for (int i = 0; i < cameras; ++i) {
      const std::string suffix = "_" + std::to_string(i) + ".png";
      RIR_ASSIGN_OR_RETURN(RgbdImage image, LoadRgbd(dir, suffix, i));
      frame.images.push_back(std::move(image));
      std::optional<Rigid3d> pose;
      if (poses && poses.IsSequence() && i < static_cast<int>(poses.size()) &&
          poses[i].IsMap()) {
        RIR_ASSIGN_OR_RETURN(
            pose, Rigid3dFromYaml(poses[i], file + ": world_from_camera[" +
                                                std::to_string(i) + "]"));
      }
      frame.world_from_camera.push_back(pose);
      std::optional<LabelMap> labels;
      std::error_code ec;
      if (fs::exists(dir + "/labels" + suffix, ec)) {
        RIR_ASSIGN_OR_RETURN(cv::Mat ids,
                             ReadLabelImage(dir + "/labels" + suffix));
        labels = LabelMap{ids};
      }
      frame.labels.push_back(std::move(labels));
    }
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(file + ": bad frame description: " + e.msg);
  }
  return frame;
}

}  // namespace

Status RegisterVisionTypes(TypeRegistry& registry) {
  std::vector<TypeInfo> infos;
  infos.push_back(MakeInfo<Rigid3d>(
      "rigid transform b_from_a",
      [](const Rigid3d& pose, const std::string& path) {
        YAML::Emitter out;
        out.SetDoublePrecision(17);
        Rigid3dToYaml(pose, out);
        return WriteYaml(path, out);
      },
      [](const std::string& path) -> StatusOr<Rigid3d> {
        RIR_ASSIGN_OR_RETURN(YAML::Node root, LoadYamlFile(path));
        return Rigid3dFromYaml(root, path);
      }));
  infos.push_back(MakeInfo<Pose2d>(
      "planar base pose (x, y, yaw)",
      [](const Pose2d& pose, const std::string& path) {
        YAML::Emitter out;
        out.SetDoublePrecision(17);
        out << YAML::BeginMap << YAML::Key << "x_m" << YAML::Value << pose.x_m
            << YAML::Key << "y_m" << YAML::Value << pose.y_m << YAML::Key
            << "yaw_rad" << YAML::Value << pose.yaw_rad << YAML::EndMap;
        return WriteYaml(path, out);
      },
      [](const std::string& path) -> StatusOr<Pose2d> {
        RIR_ASSIGN_OR_RETURN(YAML::Node root, LoadYamlFile(path));
        try {
          return Pose2d{root["x_m"].as<double>(), root["y_m"].as<double>(),
                        root["yaw_rad"].as<double>()};
        } catch (const YAML::Exception& e) {
          return InvalidArgumentError(path +
                                      ": needs numbers x_m, y_m, "
                                      "yaw_rad: " +
                                      e.msg);
        }
      }));
  infos.push_back(MakeInfo<Camera>("pinhole RGB-D camera", WriteCameraYaml,
                                   ReadCameraYaml));
  infos.push_back(MakeInfo<Rig>(
      "camera rig",
      [](const Rig& rig, const std::string& path) {
        return WriteRigYaml(rig, path);
      },
      ReadRigYaml));
  infos.push_back(MakeInfo<RgbdImage>(
      "RGB-D image (BGR8 colour, float-metre depth)",
      [](const RgbdImage& image, const std::string& dir) {
        RIR_RETURN_IF_ERROR(SaveRgbd(image, dir, ".png"));
        YAML::Emitter out;
        out << YAML::BeginMap << YAML::Key << "camera_index" << YAML::Value
            << image.camera_index << YAML::EndMap;
        return WriteYaml(dir + "/rgbd.yaml", out);
      },
      [](const std::string& dir) -> StatusOr<RgbdImage> {
        RIR_ASSIGN_OR_RETURN(YAML::Node root, LoadYamlFile(dir + "/rgbd.yaml"));
        int camera_index = 0;
        try {
          camera_index = root["camera_index"].as<int>();
        } catch (const YAML::Exception& e) {
          return InvalidArgumentError(dir +
                                      "/rgbd.yaml: camera_index: " + e.msg);
        }
        return LoadRgbd(dir, ".png", camera_index);
      }));
  infos.push_back(MakeInfo<LabelMap>(
      "instance label map (int32, 0 = no label)",
      [](const LabelMap& labels, const std::string& path) {
        return WriteLabelImage(path, labels.ids);
      },
      [](const std::string& path) -> StatusOr<LabelMap> {
        RIR_ASSIGN_OR_RETURN(cv::Mat ids, ReadLabelImage(path));
        return LabelMap{ids};
      }));
  infos.push_back(MakeInfo<RigFrame>("rig frame (one RGB-D image per camera)",
                                     SaveRigFrame, LoadRigFrame));
  infos.push_back(MakeInfo<Trajectory>(
      "trajectory (timestamped poses)",
      [](const Trajectory& t, const std::string& path) {
        return WriteTumTrajectory(t, path);
      },
      ReadTumTrajectory));
  infos.push_back(MakeInfo<InstanceTable>(
      "instance table (id -> category, movable, colour)", WriteInstanceTable,
      ReadInstanceTable));
  for (TypeInfo& info : infos) {
    SetVisionTypeCodec(&info);
    RIR_RETURN_IF_ERROR(registry.Register(std::move(info)));
  }
  return RegisterSequenceTypes(registry);
}

}  // namespace rir
