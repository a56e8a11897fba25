#include "engine/vision/io/ply_writer.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "engine/runtime/report.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"

namespace rir {

Status WritePly(const std::string& path, const ColoredCloud& cloud,
                PlyEncoding encoding) {
  const size_t n = cloud.points.size();
  if (!cloud.colors_bgr.empty() && cloud.colors_bgr.size() != n) {
    return InvalidArgumentError(
        path + ": " + std::to_string(n) + " points but " +
        std::to_string(cloud.colors_bgr.size()) + " colours");
  }
  const bool binary = encoding == PlyEncoding::kBinary;
  std::string out = "ply\nformat ";
  out += binary ? "binary_little_endian" : "ascii";
  out += " 1.0\ncomment written by rir\nelement vertex " + std::to_string(n) +
         "\nproperty float x\nproperty float y\nproperty float z\n"
         "property uchar red\nproperty uchar green\nproperty uchar blue\n"
         "end_header\n";
  const size_t header = out.size();
  if (binary) {
    static_assert(sizeof(float) == 4, "PLY float is 32-bit");
    out.resize(header + n * 15);
    char* p = out.data() + header;
    for (size_t i = 0; i < n; ++i) {
      const float xyz[3] = {static_cast<float>(cloud.points[i].x()),
                            static_cast<float>(cloud.points[i].y()),
                            static_cast<float>(cloud.points[i].z())};
      std::memcpy(p, xyz, 12);  // x86/ARM little-endian hosts only
      const cv::Vec3b bgr = cloud.colors_bgr.empty() ? cv::Vec3b(255, 255, 255)
                                                     : cloud.colors_bgr[i];
      p[12] = static_cast<char>(bgr[2]);
      p[13] = static_cast<char>(bgr[1]);
      p[14] = static_cast<char>(bgr[0]);
      p += 15;
    }
  } else {
    char line[128];
    for (size_t i = 0; i < n; ++i) {
      const cv::Vec3b bgr = cloud.colors_bgr.empty() ? cv::Vec3b(255, 255, 255)
                                                     : cloud.colors_bgr[i];
      std::snprintf(line, sizeof(line), "%.6f %.6f %.6f %d %d %d\n",
                    cloud.points[i].x(), cloud.points[i].y(),
                    cloud.points[i].z(), bgr[2], bgr[1], bgr[0]);
      out += line;
    }
  }
  return WriteFileAtomically(path, out);
}

Status AppendRgbdToCloud(const Camera& camera, const Rigid3d& world_from_camera,
                         const RgbdImage& image, const LabelMap* labels,
                         const InstanceTable* instances, CloudColoring coloring,
                         int pixel_stride, ColoredCloud* cloud) {
  if (pixel_stride < 1) {
    return InvalidArgumentError(
        "pixel_stride = " + std::to_string(pixel_stride) +
        " violates pixel_stride >= 1");
  }
  if (image.depth.type() != CV_32FC1 || image.color.type() != CV_8UC3 ||
      image.depth.size() != image.color.size() ||
      image.depth.cols != camera.width || image.depth.rows != camera.height) {
    return InvalidArgumentError("camera " + camera.name +
                                ": RGB-D image does not match the camera (" +
                                std::to_string(image.depth.cols) + "x" +
                                std::to_string(image.depth.rows) + " vs " +
                                std::to_string(camera.width) + "x" +
                                std::to_string(camera.height) + ")");
  }
  if (coloring == CloudColoring::kInstance &&
      (labels == nullptr || labels->ids.size() != image.depth.size() ||
       labels->ids.type() != CV_32SC1)) {
    return InvalidArgumentError("camera " + camera.name +
                                ": colouring by instance needs a label map "
                                "of the image's size");
  }
  const Eigen::Matrix3d r = world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d& t = world_from_camera.translation;
  const cv::Vec3b unlabelled(128, 128, 128);
  for (int v = 0; v < image.depth.rows; v += pixel_stride) {
    const float* depth = image.depth.ptr<float>(v);
    for (int u = 0; u < image.depth.cols; u += pixel_stride) {
      const double z = depth[u];
      if (!(z > 0) || z < camera.depth_min_m || z > camera.depth_max_m) {
        continue;
      }
      const Eigen::Vector3d p((u - camera.cx) / camera.fx * z,
                              (v - camera.cy) / camera.fy * z, z);
      cloud->points.push_back(r * p + t);
      if (coloring == CloudColoring::kRgb) {
        cloud->colors_bgr.push_back(image.color.at<cv::Vec3b>(v, u));
      } else {
        const int32_t id = labels->ids.at<int32_t>(v, u);
        const InstanceInfo* info = instances ? instances->Find(id) : nullptr;
        cloud->colors_bgr.push_back(
            id == 0 ? unlabelled
                    : (info ? info->color_bgr : DefaultInstanceColor(id)));
      }
    }
  }
  return Status::Ok();
}

}  // namespace rir

namespace rir {
namespace {

constexpr char kLabelledComment[] = "comment rir labelled_cloud 1";
constexpr size_t kLabelledRecord = 21;  // 3 float, 3 uchar, int, ushort
constexpr char kLabelledProperties[] =
    "property float x\nproperty float y\nproperty float z\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    "property int instance\nproperty ushort category\n";

}  // namespace

Status WriteLabelledPly(const std::string& path, const LabelledCloud& cloud) {
  const size_t n = cloud.points.size();
  if (cloud.colors_bgr.size() != n || cloud.instances.size() != n ||
      cloud.categories.size() != n) {
    return InvalidArgumentError(path + ": " + std::to_string(n) +
                                " points but colours, instances or "
                                "categories of another count");
  }
  std::string out = "ply\nformat binary_little_endian 1.0\n";
  out += std::string(kLabelledComment) + "\n";
  for (size_t i = 0; i < cloud.category_names.size(); ++i) {
    const std::string& name = cloud.category_names[i];
    if (name.find_first_of("\r\n") != std::string::npos) {
      return InvalidArgumentError(path + ": category name '" + name +
                                  "' spans lines");
    }
    out += "comment category " + std::to_string(i + 1) + " " + name + "\n";
  }
  out += "element vertex " + std::to_string(n) + "\n" + kLabelledProperties +
         "end_header\n";
  const size_t header = out.size();
  out.resize(header + n * kLabelledRecord);
  char* p = out.data() + header;
  for (size_t i = 0; i < n; ++i) {  // x86/ARM little-endian hosts only
    std::memcpy(p, cloud.points[i].data(), 12);
    p[12] = static_cast<char>(cloud.colors_bgr[i][2]);
    p[13] = static_cast<char>(cloud.colors_bgr[i][1]);
    p[14] = static_cast<char>(cloud.colors_bgr[i][0]);
    std::memcpy(p + 15, &cloud.instances[i], 4);
    std::memcpy(p + 19, &cloud.categories[i], 2);
    p += kLabelledRecord;
  }
  return WriteFileAtomically(path, out);
}

StatusOr<LabelledCloud> ReadLabelledPly(const std::string& path) {
  RIR_ASSIGN_OR_RETURN(std::string bytes, ReadImageBytes(path));
  const size_t end = bytes.find("end_header\n");
  if (bytes.compare(0, 4, "ply\n") != 0 || end == std::string::npos) {
    return InvalidArgumentError(path + ": not a PLY file (no 'ply' / "
                                "'end_header')");
  }
  const std::string head = bytes.substr(0, end);
  if (head.find("format binary_little_endian 1.0\n") == std::string::npos) {
    return InvalidArgumentError(path + ": not binary little-endian PLY");
  }
  if (head.find(std::string(kLabelledComment) + "\n") == std::string::npos) {
    return InvalidArgumentError(path + ": not a rir labelled cloud version 1 "
                                "(no '" + kLabelledComment + "')");
  }
  if (head.find(kLabelledProperties) == std::string::npos) {
    return InvalidArgumentError(path + ": vertex properties are not "
                                "x y z red green blue instance category");
  }
  LabelledCloud cloud;
  size_t n = 0;
  bool have_count = false;
  size_t pos = 0;
  while (pos < head.size()) {
    size_t eol = head.find('\n', pos);
    if (eol == std::string::npos) eol = head.size();
    const std::string line = head.substr(pos, eol - pos);
    pos = eol + 1;
    if (line.rfind("element vertex ", 0) == 0) {
      char* stop = nullptr;
      const unsigned long long v = std::strtoull(line.c_str() + 15, &stop, 10);
      if (stop == line.c_str() + 15 || *stop != '\0') {
        return InvalidArgumentError(path + ": bad line '" + line + "'");
      }
      n = static_cast<size_t>(v);
      have_count = true;
    } else if (line.rfind("element ", 0) == 0) {
      return InvalidArgumentError(path + ": unexpected '" + line + "'");
    } else if (line.rfind("comment category ", 0) == 0) {
      const size_t space = line.find(' ', 17);
      const long id = std::strtol(line.c_str() + 17, nullptr, 10);
      if (space == std::string::npos ||
          id != static_cast<long>(cloud.category_names.size()) + 1) {
        return InvalidArgumentError(path + ": bad line '" + line + "'");
      }
      cloud.category_names.push_back(line.substr(space + 1));
    }
  }
  if (!have_count) {
    return InvalidArgumentError(path + ": no 'element vertex N' line");
  }
  const size_t body = bytes.size() - (end + 11);
  if (n > body / kLabelledRecord || body != n * kLabelledRecord) {
    return DataLossError(path + ": header says " + std::to_string(n) +
                         " points (" + std::to_string(n * kLabelledRecord) +
                         " bytes), the file holds " + std::to_string(body) +
                         " bytes of them");
  }
  cloud.points.resize(n);
  cloud.colors_bgr.resize(n);
  cloud.instances.resize(n);
  cloud.categories.resize(n);
  const char* p = bytes.data() + end + 11;
  for (size_t i = 0; i < n; ++i, p += kLabelledRecord) {
    std::memcpy(cloud.points[i].data(), p, 12);
    cloud.colors_bgr[i] = cv::Vec3b(static_cast<uint8_t>(p[14]),
                                    static_cast<uint8_t>(p[13]),
                                    static_cast<uint8_t>(p[12]));
    std::memcpy(&cloud.instances[i], p + 15, 4);
    std::memcpy(&cloud.categories[i], p + 19, 2);
    if (cloud.categories[i] > cloud.category_names.size()) {
      return InvalidArgumentError(path + ": point " + std::to_string(i) +
                                  " has category " +
                                  std::to_string(cloud.categories[i]) +
                                  " beyond the header's list");
    }
  }
  return cloud;
}

}  // namespace rir
