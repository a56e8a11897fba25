#include "engine/vision/io/ply_writer.h"

#include <cstdio>
#include <cstring>

#include "engine/runtime/report.h"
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
