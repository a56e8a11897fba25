#include "engine/vision/io/rig_io.h"

#include <cmath>
#include <set>
#include <sstream>

#include "engine/runtime/report.h"
#include "engine/runtime/yaml_error.h"
#include "engine/vision/io/trajectory_io.h"

namespace rir {
namespace {

// Largest camera width / height accepted: far above any camera.
constexpr int kMaxImageSidePx = 100000;

std::string FormatNumber(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string LineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? std::to_string(mark.line + 1) : "?";
}

StatusOr<double> GetNumber(const YAML::Node& map, const std::string& key,
                           const std::string& where) {
  const YAML::Node value = map[key];
  if (!value) return InvalidArgumentError(where + "." + key + " is missing");
  try {
    const double v = value.as<double>();
    if (!std::isfinite(v)) throw YAML::Exception(value.Mark(), "non-finite");
    return v;
  } catch (const YAML::Exception&) {
    return InvalidArgumentError(where + "." + key + " = '" +
                                (value.IsScalar() ? value.Scalar() : "...") +
                                "' is not a number");
  }
}

StatusOr<std::vector<double>> GetNumbers(const YAML::Node& map,
                                         const std::string& key, size_t n,
                                         const std::string& where) {
  const YAML::Node value = map[key];
  if (!value || !value.IsSequence() || value.size() != n) {
    return InvalidArgumentError(where + "." + key + " must be a list of " +
                                std::to_string(n) + " numbers");
  }
  std::vector<double> out;
  for (const YAML::Node& x : value) {
    try {
      out.push_back(x.as<double>());
    } catch (const YAML::Exception&) {
      return InvalidArgumentError(where + "." + key + " has a non-number '" +
                                  (x.IsScalar() ? x.Scalar() : "...") + "'");
    }
  }
  return out;
}

bool IsFolderName(const std::string& name) {
  if (name.empty() || name == "." || name == ".." || name == "labels") {
    return false;
  }
  for (char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ||
          c == '.')) {
      return false;
    }
  }
  return true;
}

Status CheckCamera(const Camera& c, const std::string& where) {
  auto bad = [&](const std::string& what) {
    return InvalidArgumentError(where + ": " + what);
  };
  if (!IsFolderName(c.name)) {
    return bad("name '" + c.name +
               "' must be a folder name (letters, digits, _ - .; not "
               "'labels')");
  }
  if (c.width <= 0 || c.height <= 0) {
    return bad("width and height must be > 0, got " + std::to_string(c.width) +
               "x" + std::to_string(c.height));
  }
  if (!(c.fx > 0) || !(c.fy > 0)) return bad("fx and fy must be > 0");
  if (!(c.depth_min_m >= 0) || !(c.depth_max_m > c.depth_min_m)) {
    return bad("needs 0 <= depth_min_m < depth_max_m, got " +
               std::to_string(c.depth_min_m) + " and " +
               std::to_string(c.depth_max_m));
  }
  return Status::Ok();
}

void EmitDouble(YAML::Emitter& out, const char* key, double v) {
  out << YAML::Key << key << YAML::Value << v;
}

}  // namespace

std::string YamlWhere(const std::string& source, const YAML::Node& node) {
  return source + ":" + LineOf(node) + ": ";
}

StatusOr<Rigid3d> Rigid3dFromYaml(const YAML::Node& node,
                                  const std::string& where) {
  if (!node || !node.IsMap()) {
    return InvalidArgumentError(
        where + " must be a mapping with translation_m and quaternion_xyzw");
  }
  RIR_ASSIGN_OR_RETURN(std::vector<double> t,
                       GetNumbers(node, "translation_m", 3, where));
  RIR_ASSIGN_OR_RETURN(std::vector<double> q,
                       GetNumbers(node, "quaternion_xyzw", 4, where));
  const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
  if (std::abs(quat.norm() - 1.0) > 1e-3) {
    return InvalidArgumentError(where + ".quaternion_xyzw has norm " +
                                std::to_string(quat.norm()) + ", must be 1");
  }
  return Rigid3d(quat, Eigen::Vector3d(t[0], t[1], t[2]));
}

void Rigid3dToYaml(const Rigid3d& pose, YAML::Emitter& out) {
  const Eigen::Vector3d& t = pose.translation;
  const Eigen::Quaterniond& q = pose.rotation;
  out << YAML::BeginMap;
  out << YAML::Key << "translation_m" << YAML::Value << YAML::Flow
      << YAML::BeginSeq << t.x() << t.y() << t.z() << YAML::EndSeq;
  out << YAML::Key << "quaternion_xyzw" << YAML::Value << YAML::Flow
      << YAML::BeginSeq << q.x() << q.y() << q.z() << q.w() << YAML::EndSeq;
  out << YAML::EndMap;
}

StatusOr<Camera> CameraFromYaml(const YAML::Node& node,
                                const std::string& where) {
  if (!node.IsMap()) return InvalidArgumentError(where + " must be a mapping");
  Camera c;
  const YAML::Node name = node["name"];
  if (!name || !name.IsScalar()) {
    return InvalidArgumentError(where + ".name is missing");
  }
  c.name = name.Scalar();
  RIR_ASSIGN_OR_RETURN(double w, GetNumber(node, "width", where));
  RIR_ASSIGN_OR_RETURN(double h, GetNumber(node, "height", where));
  if (w != std::floor(w) || h != std::floor(h)) {
    return InvalidArgumentError(where + ": width and height must be integers");
  }
  // Checked before the conversion to int, which is undefined out of range.
  if (!(w >= 1 && w <= kMaxImageSidePx && h >= 1 && h <= kMaxImageSidePx)) {
    return InvalidArgumentError(where + ": width and height must be in 1.." +
                                std::to_string(kMaxImageSidePx) + " px, got " +
                                FormatNumber(w) + "x" + FormatNumber(h));
  }
  c.width = static_cast<int>(w);
  c.height = static_cast<int>(h);
  RIR_ASSIGN_OR_RETURN(c.fx, GetNumber(node, "fx", where));
  RIR_ASSIGN_OR_RETURN(c.fy, GetNumber(node, "fy", where));
  RIR_ASSIGN_OR_RETURN(c.cx, GetNumber(node, "cx", where));
  RIR_ASSIGN_OR_RETURN(c.cy, GetNumber(node, "cy", where));
  RIR_ASSIGN_OR_RETURN(c.depth_min_m, GetNumber(node, "depth_min_m", where));
  RIR_ASSIGN_OR_RETURN(c.depth_max_m, GetNumber(node, "depth_max_m", where));
  RIR_ASSIGN_OR_RETURN(
      c.base_from_camera,
      Rigid3dFromYaml(node["base_from_camera"], where + ".base_from_camera"));
  RIR_RETURN_IF_ERROR(CheckCamera(c, where));
  return c;
}

void CameraToYaml(const Camera& c, YAML::Emitter& out) {
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << c.name;
  out << YAML::Key << "width" << YAML::Value << c.width;
  out << YAML::Key << "height" << YAML::Value << c.height;
  EmitDouble(out, "fx", c.fx);
  EmitDouble(out, "fy", c.fy);
  EmitDouble(out, "cx", c.cx);
  EmitDouble(out, "cy", c.cy);
  EmitDouble(out, "depth_min_m", c.depth_min_m);
  EmitDouble(out, "depth_max_m", c.depth_max_m);
  out << YAML::Key << "base_from_camera" << YAML::Value;
  Rigid3dToYaml(c.base_from_camera, out);
  out << YAML::EndMap;
}

Status CheckRig(const Rig& rig) {
  if (rig.cameras.empty()) return InvalidArgumentError("rig has no cameras");
  if (!(rig.depth_png_scale > 0)) {
    return InvalidArgumentError("depth_png_scale must be > 0");
  }
  std::set<std::string> names;
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const std::string where = "cameras[" + std::to_string(i) + "]";
    RIR_RETURN_IF_ERROR(CheckCamera(rig.cameras[i], where));
    if (!names.insert(rig.cameras[i].name).second) {
      return InvalidArgumentError(where + ": duplicate camera name '" +
                                  rig.cameras[i].name + "'");
    }
  }
  return Status::Ok();
}

StatusOr<Rig> ParseRigYaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(source + ":" + std::to_string(e.mark.line + 1) +
                                ": not valid YAML: " + YamlErrorText(e));
  }
  if (!root.IsMap()) {
    return InvalidArgumentError(source +
                                ": expected a mapping with "
                                "depth_png_scale and cameras");
  }
  Rig rig;
  RIR_ASSIGN_OR_RETURN(
      rig.depth_png_scale,
      GetNumber(root, "depth_png_scale", YamlWhere(source, root) + "rig"));
  if (!(rig.depth_png_scale > 0)) {
    return InvalidArgumentError(YamlWhere(source, root["depth_png_scale"]) +
                                "depth_png_scale must be > 0");
  }
  const YAML::Node cameras = root["cameras"];
  if (!cameras || !cameras.IsSequence() || cameras.size() == 0) {
    return InvalidArgumentError(source + ": cameras must be a non-empty list");
  }
  for (size_t i = 0; i < cameras.size(); ++i) {
    const std::string where =
        YamlWhere(source, cameras[i]) + "cameras[" + std::to_string(i) + "]";
    RIR_ASSIGN_OR_RETURN(Camera c, CameraFromYaml(cameras[i], where));
    if (rig.FindCamera(c.name) >= 0) {
      return InvalidArgumentError(where + ": duplicate camera name '" + c.name +
                                  "'");
    }
    rig.cameras.push_back(c);
  }
  return rig;
}

StatusOr<Rig> ReadRigYaml(const std::string& path) {
  RIR_ASSIGN_OR_RETURN(std::string text, ReadTextFile(path));
  return ParseRigYaml(text, path);
}

std::string FormatRigYaml(const Rig& rig) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "depth_png_scale" << YAML::Value << rig.depth_png_scale;
  out << YAML::Key << "cameras" << YAML::Value << YAML::BeginSeq;
  for (const Camera& c : rig.cameras) CameraToYaml(c, out);
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Status WriteRigYaml(const Rig& rig, const std::string& path) {
  Status check = CheckRig(rig);
  if (!check.ok()) return check.WithContext(path);
  return WriteFileAtomically(path, FormatRigYaml(rig));
}

StatusOr<Camera> ReadCameraYaml(const std::string& path) {
  RIR_ASSIGN_OR_RETURN(std::string text, ReadTextFile(path));
  try {
    const YAML::Node root = YAML::Load(text);
    return CameraFromYaml(root, YamlWhere(path, root) + "camera");
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(path + ":" + std::to_string(e.mark.line + 1) +
                                ": not valid YAML: " + YamlErrorText(e));
  }
}

Status WriteCameraYaml(const Camera& camera, const std::string& path) {
  RIR_RETURN_IF_ERROR(CheckCamera(camera, path));
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  CameraToYaml(camera, out);
  return WriteFileAtomically(path, std::string(out.c_str()) + "\n");
}

}  // namespace rir
