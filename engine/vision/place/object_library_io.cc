// Storage of the object library: DIR/library.yaml + DIR/clusters.bin.
//
// library.yaml (yaml-cpp):
//   format: rir.object_library   version: 1   made_by: <node or tool>
//   clusters_file: clusters.bin  num_clusters: C  num_points: P
//   objects:                     # ascending id
//     - id, category, num_images, num_dense_points, look_alikes: [ids]
//       box: {translation_m, quaternion_xyzw, size_m}   # world_from_object
//       mean_normal: [x, y, z]                          # object frame
//       color_hist: [16x4x4 floats]   normal_hist: [8x16 floats]
//       clusters:                     # in clusters.bin order
//         - points: N
//           world_from_cluster: {translation_m, quaternion_xyzw}
//           members: [[tick, camera, tx, ty, tz, qx, qy, qz, qw], ...]
//                    # cluster_from_camera of each member image
// clusters.bin (little-endian):
//   char[8]  magic "RIROBJL\0"
//   uint32   version (1)
//   uint32   C clusters
//   uint64   P points in all
//   C times: int32 object id, uint32 cluster index within the object,
//            uint32 N points, then N x float32[3] xyz (metres, cluster
//            frame), then N x float32[128] SIFT descriptors
// The reader checks the header, each cluster record against the file size
// before allocating, and every count against library.yaml.

#include <yaml-cpp/yaml.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/runtime/report.h"
#include "engine/runtime/yaml_error.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/ply_writer.h"
#include "engine/vision/place/object_library.h"

namespace rir {
namespace {

constexpr char kMagic[8] = {'R', 'I', 'R', 'O', 'B', 'J', 'L', '\0'};

template <typename T>
void Put(std::string* s, T v) {  // the machines we build for are LE
  s->append(reinterpret_cast<const char*>(&v), sizeof(T));
}

void EmitPose(YAML::Emitter& y, const Rigid3d& p) {
  y << YAML::BeginMap;
  y << YAML::Key << "translation_m" << YAML::Flow << YAML::BeginSeq
    << p.translation.x() << p.translation.y() << p.translation.z()
    << YAML::EndSeq;
  y << YAML::Key << "quaternion_xyzw" << YAML::Flow << YAML::BeginSeq
    << p.rotation.x() << p.rotation.y() << p.rotation.z() << p.rotation.w()
    << YAML::EndSeq;
  y << YAML::EndMap;
}

Rigid3d ReadPose(const YAML::Node& n) {
  const YAML::Node t = n["translation_m"], q = n["quaternion_xyzw"];
  if (!t || !q || t.size() != 3 || q.size() != 4) {
    throw YAML::Exception(n.Mark(), "pose needs translation_m[3] and "
                                    "quaternion_xyzw[4]");
  }
  return Rigid3d(Eigen::Quaterniond(q[3].as<double>(), q[0].as<double>(),
                                    q[1].as<double>(), q[2].as<double>()),
                 Eigen::Vector3d(t[0].as<double>(), t[1].as<double>(),
                                 t[2].as<double>()));
}

std::vector<float> ReadFloats(const YAML::Node& n, size_t expected,
                              const char* what) {
  if (!n || !n.IsSequence() || n.size() != expected) {
    throw YAML::Exception(n ? n.Mark() : YAML::Mark::null_mark(),
                          std::string(what) + " needs " +
                              std::to_string(expected) + " numbers");
  }
  std::vector<float> v;
  for (const auto& x : n) v.push_back(x.as<float>());
  return v;
}

}  // namespace

Status SaveObjectLibrary(const ObjectLibrary& library, const std::string& dir) {
  std::string bin(kMagic, 8);
  uint32_t num_clusters = 0;
  uint64_t num_points = 0;
  for (const ObjectModel& o : library.objects) {
    num_clusters += static_cast<uint32_t>(o.clusters.size());
    for (const ObjectCluster& c : o.clusters) num_points += c.num_points();
  }
  Put<uint32_t>(&bin, ObjectLibrary::kVersion);
  Put<uint32_t>(&bin, num_clusters);
  Put<uint64_t>(&bin, num_points);
  for (const ObjectModel& o : library.objects) {
    for (size_t k = 0; k < o.clusters.size(); ++k) {
      const ObjectCluster& c = o.clusters[k];
      if (c.descriptors.rows != c.num_points() ||
          (c.num_points() > 0 && (c.descriptors.cols != 128 ||
                                  c.descriptors.type() != CV_32F))) {
        return InvalidArgumentError(
            "SaveObjectLibrary: object " + std::to_string(o.id) +
            " cluster " + std::to_string(k) +
            ": descriptors are not one CV_32F row of 128 per point");
      }
      Put<int32_t>(&bin, o.id);
      Put<uint32_t>(&bin, static_cast<uint32_t>(k));
      Put<uint32_t>(&bin, static_cast<uint32_t>(c.num_points()));
      for (const Eigen::Vector3f& p : c.points) {
        for (int i = 0; i < 3; ++i) Put<float>(&bin, p[i]);
      }
      for (int r = 0; r < c.descriptors.rows; ++r) {
        bin.append(reinterpret_cast<const char*>(c.descriptors.ptr<float>(r)),
                   128 * sizeof(float));
      }
    }
  }
  YAML::Emitter y;
  y.SetDoublePrecision(9);
  y.SetFloatPrecision(7);
  y << YAML::BeginMap;
  y << YAML::Key << "format" << YAML::Value << ObjectLibrary::kFormat;
  y << YAML::Key << "version" << YAML::Value << ObjectLibrary::kVersion;
  y << YAML::Key << "made_by" << YAML::Value << library.made_by;
  y << YAML::Key << "clusters_file" << YAML::Value << "clusters.bin";
  y << YAML::Key << "num_clusters" << YAML::Value << num_clusters;
  y << YAML::Key << "num_points" << YAML::Value << num_points;
  y << YAML::Key << "objects" << YAML::Value << YAML::BeginSeq;
  for (const ObjectModel& o : library.objects) {
    y << YAML::BeginMap;
    y << YAML::Key << "id" << YAML::Value << o.id;
    y << YAML::Key << "category" << YAML::Value << o.category;
    y << YAML::Key << "num_images" << YAML::Value << o.num_images;
    y << YAML::Key << "num_dense_points" << YAML::Value << o.num_dense_points;
    y << YAML::Key << "look_alikes" << YAML::Value << YAML::Flow
      << o.look_alikes;
    y << YAML::Key << "box" << YAML::Value << YAML::BeginMap;
    const Rigid3d& b = o.box.world_from_object;
    y << YAML::Key << "translation_m" << YAML::Flow << YAML::BeginSeq
      << b.translation.x() << b.translation.y() << b.translation.z()
      << YAML::EndSeq;
    y << YAML::Key << "quaternion_xyzw" << YAML::Flow << YAML::BeginSeq
      << b.rotation.x() << b.rotation.y() << b.rotation.z() << b.rotation.w()
      << YAML::EndSeq;
    y << YAML::Key << "size_m" << YAML::Flow << YAML::BeginSeq
      << o.box.size_m.x() << o.box.size_m.y() << o.box.size_m.z()
      << YAML::EndSeq;
    y << YAML::EndMap;
    y << YAML::Key << "mean_normal" << YAML::Value << YAML::Flow
      << YAML::BeginSeq << o.mean_normal.x() << o.mean_normal.y()
      << o.mean_normal.z() << YAML::EndSeq;
    y << YAML::Key << "color_hist" << YAML::Value << YAML::Flow
      << o.color_hist;
    y << YAML::Key << "normal_hist" << YAML::Value << YAML::Flow
      << o.normal_hist;
    y << YAML::Key << "clusters" << YAML::Value << YAML::BeginSeq;
    for (const ObjectCluster& c : o.clusters) {
      y << YAML::BeginMap;
      y << YAML::Key << "points" << YAML::Value << c.num_points();
      y << YAML::Key << "world_from_cluster" << YAML::Value;
      EmitPose(y, c.world_from_cluster);
      y << YAML::Key << "members" << YAML::Value << YAML::BeginSeq;
      for (const ClusterMember& m : c.members) {
        const Rigid3d& p = m.cluster_from_camera;
        y << YAML::Flow << YAML::BeginSeq << m.key.tick << m.key.camera
          << p.translation.x() << p.translation.y() << p.translation.z()
          << p.rotation.x() << p.rotation.y() << p.rotation.z()
          << p.rotation.w() << YAML::EndSeq;
      }
      y << YAML::EndSeq << YAML::EndMap;
    }
    y << YAML::EndSeq << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::EndMap;
  if (!y.good()) {
    return InternalError("SaveObjectLibrary: YAML: " + y.GetLastError());
  }
  // The bin first: a reader finding the new yaml finds its bin too.
  RIR_RETURN_IF_ERROR(WriteFileAtomically(dir + "/clusters.bin", bin));
  return WriteFileAtomically(dir + "/library.yaml",
                             std::string(y.c_str()) + "\n");
}

StatusOr<ObjectLibrary> LoadObjectLibrary(const std::string& dir) {
  const std::string yaml_path = dir + "/library.yaml";
  const std::string bin_path = dir + "/clusters.bin";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(yaml_path, ec)) {
    return NotFoundError(yaml_path + ": object library file missing");
  }
  ObjectLibrary lib;
  uint64_t yaml_points = 0;
  uint32_t yaml_clusters = 0;
  try {
    const YAML::Node root = YAML::LoadFile(yaml_path);
    if (!root["format"] || root["format"].as<std::string>() !=
                               ObjectLibrary::kFormat) {
      return InvalidArgumentError(yaml_path + ": format is not " +
                                  std::string(ObjectLibrary::kFormat));
    }
    const int version = root["version"] ? root["version"].as<int>() : -1;
    if (version != ObjectLibrary::kVersion) {
      return InvalidArgumentError(
          yaml_path + ": format version " + std::to_string(version) +
          ", this build reads version " +
          std::to_string(ObjectLibrary::kVersion));
    }
    lib.made_by = root["made_by"] ? root["made_by"].as<std::string>() : "";
    yaml_clusters = root["num_clusters"].as<uint32_t>();
    yaml_points = root["num_points"].as<uint64_t>();
    for (const YAML::Node& on : root["objects"]) {
      ObjectModel o;
      o.id = on["id"].as<int32_t>();
      o.category = on["category"].as<std::string>();
      o.num_images = on["num_images"].as<int>();
      o.num_dense_points = on["num_dense_points"].as<int64_t>();
      for (const auto& x : on["look_alikes"]) {
        o.look_alikes.push_back(x.as<int32_t>());
      }
      const YAML::Node box = on["box"];
      o.box.world_from_object = ReadPose(box);
      const std::vector<float> size = ReadFloats(box["size_m"], 3, "size_m");
      o.box.size_m = Eigen::Vector3d(size[0], size[1], size[2]);
      const std::vector<float> mn =
          ReadFloats(on["mean_normal"], 3, "mean_normal");
      o.mean_normal = Eigen::Vector3d(mn[0], mn[1], mn[2]);
      o.color_hist = ReadFloats(on["color_hist"], kColorBins, "color_hist");
      o.normal_hist = ReadFloats(on["normal_hist"], kNormalBins, "normal_hist");
      for (const YAML::Node& cn : on["clusters"]) {
        ObjectCluster c;
        c.points.resize(cn["points"].as<uint32_t>());
        c.world_from_cluster = ReadPose(cn["world_from_cluster"]);
        for (const YAML::Node& mn2 : cn["members"]) {
          if (mn2.size() != 9) {
            throw YAML::Exception(mn2.Mark(), "a member needs 9 numbers");
          }
          ClusterMember m;
          m.key.tick = mn2[0].as<int64_t>();
          m.key.camera = mn2[1].as<int>();
          m.cluster_from_camera = Rigid3d(
              Eigen::Quaterniond(mn2[8].as<double>(), mn2[5].as<double>(),
                                 mn2[6].as<double>(), mn2[7].as<double>()),
              Eigen::Vector3d(mn2[2].as<double>(), mn2[3].as<double>(),
                              mn2[4].as<double>()));
          c.members.push_back(m);
        }
        o.clusters.push_back(std::move(c));
      }
      lib.objects.push_back(std::move(o));
    }
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(yaml_path + ": " + YamlErrorText(e));
  }
  // clusters.bin
  if (!std::filesystem::is_regular_file(bin_path, ec)) {
    return NotFoundError(bin_path + ": object library file missing");
  }
  std::ifstream in(bin_path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string bin = buffer.str();
  if (!in && !in.eof()) return InternalError(bin_path + ": cannot read");
  size_t pos = 0;
  auto need = [&](size_t n, const std::string& what) -> Status {
    if (bin.size() - pos < n) {
      return InvalidArgumentError(
          bin_path + ": truncated (" + std::to_string(bin.size()) +
          " bytes; " + what + " needs " + std::to_string(n) +
          " more at offset " + std::to_string(pos) + ")");
    }
    return Status::Ok();
  };
  auto get = [&](auto* v) {
    std::memcpy(v, bin.data() + pos, sizeof(*v));
    pos += sizeof(*v);
  };
  RIR_RETURN_IF_ERROR(need(24, "the header"));
  if (std::memcmp(bin.data(), kMagic, 8) != 0) {
    return InvalidArgumentError(bin_path + ": not an object library cluster "
                                           "file (bad magic)");
  }
  pos = 8;
  uint32_t version = 0, num_clusters = 0;
  uint64_t num_points = 0;
  get(&version);
  get(&num_clusters);
  get(&num_points);
  if (version != static_cast<uint32_t>(ObjectLibrary::kVersion)) {
    return InvalidArgumentError(
        bin_path + ": format version " + std::to_string(version) +
        ", this build reads version " +
        std::to_string(ObjectLibrary::kVersion));
  }
  if (num_clusters != yaml_clusters || num_points != yaml_points) {
    return InvalidArgumentError(
        bin_path + ": " + std::to_string(num_clusters) + " clusters / " +
        std::to_string(num_points) + " points, but " + yaml_path +
        " says " + std::to_string(yaml_clusters) + " / " +
        std::to_string(yaml_points));
  }
  uint32_t seen = 0;
  for (ObjectModel& o : lib.objects) {
    for (size_t k = 0; k < o.clusters.size(); ++k) {
      ObjectCluster& c = o.clusters[k];
      const std::string name = "cluster " + std::to_string(seen);
      RIR_RETURN_IF_ERROR(need(12, name + "'s record header"));
      int32_t id = 0;
      uint32_t index = 0, n = 0;
      get(&id);
      get(&index);
      get(&n);
      if (id != o.id || index != k || n != c.points.size()) {
        return InvalidArgumentError(
            bin_path + ": " + name + " is object " + std::to_string(id) +
            " cluster " + std::to_string(index) + " with " +
            std::to_string(n) + " points, but " + yaml_path + " says object " +
            std::to_string(o.id) + " cluster " + std::to_string(k) + " with " +
            std::to_string(c.points.size()));
      }
      RIR_RETURN_IF_ERROR(need(static_cast<size_t>(n) * 131 * 4,
                               name + "'s points and descriptors"));
      for (uint32_t i = 0; i < n; ++i) {
        for (int j = 0; j < 3; ++j) get(&c.points[i][j]);
      }
      c.descriptors.create(static_cast<int>(n), 128, CV_32F);
      if (n > 0) {
        std::memcpy(c.descriptors.data, bin.data() + pos,
                    static_cast<size_t>(n) * 128 * 4);
      }
      pos += static_cast<size_t>(n) * 128 * 4;
      ++seen;
    }
  }
  if (seen != num_clusters || pos != bin.size()) {
    return InvalidArgumentError(bin_path + ": " +
                                std::to_string(bin.size() - pos) +
                                " bytes after the last cluster");
  }
  return lib;
}

StatusOr<int> ExportObjectPly(const ObjectLibrary& library,
                              const std::string& dir) {
  int files = 0;
  for (const ObjectModel& o : library.objects) {
    const cv::Vec3b color = DefaultInstanceColor(o.id);
    for (size_t k = 0; k < o.clusters.size(); ++k) {
      const ObjectCluster& c = o.clusters[k];
      ColoredCloud cloud;
      for (const Eigen::Vector3f& p : c.points) {
        cloud.points.push_back(c.world_from_cluster * p.cast<double>());
        cloud.colors_bgr.push_back(color);
      }
      RIR_RETURN_IF_ERROR(WritePly(dir + "/object_" + std::to_string(o.id) +
                                       "_cluster_" + std::to_string(k) + ".ply",
                                   cloud));
      ++files;
    }
    // The box: 8 corners and its 12 edges (ASCII PLY, "element edge").
    std::ostringstream ply;
    ply << "ply\nformat ascii 1.0\ncomment rir object " << o.id << " ("
        << o.category << ") box, world frame, metres\n"
        << "element vertex 8\nproperty float x\nproperty float y\n"
        << "property float z\nproperty uchar red\nproperty uchar green\n"
        << "property uchar blue\nelement edge 12\nproperty int vertex1\n"
        << "property int vertex2\nend_header\n";
    for (const Eigen::Vector3d& p : o.box.CornersWorld()) {
      ply << p.x() << " " << p.y() << " " << p.z() << " " << int(color[2])
          << " " << int(color[1]) << " " << int(color[0]) << "\n";
    }
    for (int i = 0; i < 8; ++i) {
      for (int bit = 1; bit < 8; bit <<= 1) {
        if (!(i & bit)) ply << i << " " << (i | bit) << "\n";
      }
    }
    RIR_RETURN_IF_ERROR(WriteFileAtomically(
        dir + "/object_" + std::to_string(o.id) + "_box.ply", ply.str()));
    ++files;
  }
  return files;
}

}  // namespace rir
