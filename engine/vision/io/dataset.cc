#include "engine/vision/io/dataset.h"

#include <algorithm>
#include <filesystem>

namespace rir {
namespace fs = std::filesystem;

std::string GroundTruthInfo::ToString() const {
  std::string out;
  auto add = [&](bool present, const char* name) {
    if (!present) return;
    if (!out.empty()) out += ", ";
    out += name;
  };
  add(poses, "poses");
  add(labels, "labels");
  add(instances, "instances");
  add(true_rig, "true rig");
  return out.empty() ? "none" : out;
}

Status DatasetReader::Finish(const Rig& full_rig,
                             std::vector<double> timestamps_s,
                             const DatasetOptions& options) {
  const int64_t n = static_cast<int64_t>(timestamps_s.size());
  if (n == 0) return InvalidArgumentError(path_ + ": the sequence is empty");
  if (options.stride < 1) {
    return InvalidArgumentError(path_ +
                                ": stride = " + std::to_string(options.stride) +
                                " violates stride >= 1");
  }
  const int64_t last = options.last < 0 ? n - 1 : options.last;
  if (options.first < 0 || options.first >= n) {
    return OutOfRangeError(
        path_ + ": first = " + std::to_string(options.first) +
        " is outside the dataset's frames 0.." + std::to_string(n - 1));
  }
  if (last < options.first) {
    return OutOfRangeError(
        path_ + ": last = " + std::to_string(options.last) +
        " is before first = " + std::to_string(options.first));
  }
  frames_.clear();
  for (int64_t i = options.first; i <= std::min(last, n - 1);
       i += options.stride) {
    frames_.push_back(i);
  }
  timestamps_ = std::move(timestamps_s);

  camera_map_.clear();
  rig_ = full_rig;
  if (!options.cameras.empty()) {
    rig_.cameras.clear();
    for (const std::string& name : options.cameras) {
      const int index = full_rig.FindCamera(name);
      if (index < 0) {
        std::string known;
        for (const Camera& c : full_rig.cameras) {
          known += (known.empty() ? "" : ", ") + c.name;
        }
        return NotFoundError(path_ + ": no camera '" + name +
                             "' in the rig (cameras: " + known + ")");
      }
      camera_map_.push_back(index);
      rig_.cameras.push_back(full_rig.cameras[index]);
    }
  } else {
    for (size_t i = 0; i < full_rig.cameras.size(); ++i) {
      camera_map_.push_back(static_cast<int>(i));
    }
  }
  if (true_rig_) {
    Rig selected = *true_rig_;
    selected.cameras.clear();
    for (int index : camera_map_) {
      if (index >= static_cast<int>(true_rig_->cameras.size())) {
        return InvalidArgumentError(path_ +
                                    ": the ground-truth rig has fewer cameras "
                                    "than the rig");
      }
      selected.cameras.push_back(true_rig_->cameras[index]);
    }
    true_rig_ = selected;
  }
  return Status::Ok();
}

StatusOr<RigFrame> DatasetReader::ReadFrame(int64_t i) const {
  if (i < 0 || i >= num_frames()) {
    return OutOfRangeError(path_ + ": frame " + std::to_string(i) +
                           " is outside 0.." +
                           std::to_string(num_frames() - 1));
  }
  StatusOr<RigFrame> full = ReadDatasetFrame(frames_[i]);
  if (!full.ok()) {
    return full.status().WithContext("frame " + std::to_string(i) +
                                     " (dataset frame " +
                                     std::to_string(frames_[i]) + ")");
  }
  RigFrame frame;
  frame.tick = i;
  frame.timestamp_s = timestamps_[frames_[i]];
  frame.world_from_base = full->world_from_base;
  for (size_t k = 0; k < camera_map_.size(); ++k) {
    const size_t src = static_cast<size_t>(camera_map_[k]);
    RgbdImage image = std::move(full->images.at(src));
    image.camera_index = static_cast<int>(k);
    frame.images.push_back(std::move(image));
    frame.world_from_camera.push_back(src < full->world_from_camera.size()
                                          ? full->world_from_camera[src]
                                          : std::nullopt);
    frame.labels.push_back(src < full->labels.size() ? full->labels[src]
                                                     : std::nullopt);
  }
  return frame;
}

std::optional<Rigid3d> WorldFromCamera(const RigFrame& frame, const Rig& rig,
                                       int camera) {
  if (camera < 0 || camera >= static_cast<int>(rig.cameras.size())) {
    return std::nullopt;
  }
  if (camera < static_cast<int>(frame.world_from_camera.size()) &&
      frame.world_from_camera[camera]) {
    return frame.world_from_camera[camera];
  }
  if (!frame.world_from_base) return std::nullopt;
  return *frame.world_from_base * rig.cameras[camera].base_from_camera;
}

std::vector<NumberedFile> ListNumberedFiles(const std::string& dir,
                                            const std::string& prefix,
                                            const std::string& suffix) {
  std::vector<NumberedFile> files;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() ||
        name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    const std::string digits =
        name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (digits.empty() || digits.size() > 12 ||
        digits.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    files.push_back({std::stoll(digits), e.path().string()});
  }
  std::sort(files.begin(), files.end(),
            [](const NumberedFile& a, const NumberedFile& b) {
              return a.number < b.number;
            });
  return files;
}

StatusOr<std::string> FrameFolderIntrinsicsPath(const std::string& folder) {
  std::error_code ec;
  const std::string own = folder + "/camera-intrinsics.txt";
  if (fs::exists(own, ec)) return own;
  fs::path dir = fs::absolute(folder, ec).lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();  // "a/b/"
  const std::string parent =
      (dir.parent_path() / "camera-intrinsics.txt").string();
  if (fs::exists(parent, ec)) return parent;
  return NotFoundError(own + ": missing (also looked for " + parent + ")");
}

Rig OneCameraRig(const Eigen::Matrix3d& k, int width, int height,
                 double depth_png_scale) {
  Rig rig;
  rig.depth_png_scale = depth_png_scale;
  Camera cam;
  cam.name = "cam0";
  cam.width = width;
  cam.height = height;
  cam.fx = k(0, 0);
  cam.fy = k(1, 1);
  cam.cx = k(0, 2);
  cam.cy = k(1, 2);
  cam.depth_min_m = 0.1;
  cam.depth_max_m = 10.0;
  rig.cameras.push_back(cam);
  return rig;
}

StatusOr<std::string> DetectDatasetFormat(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) {
    return NotFoundError(path + ": no such dataset folder");
  }
  const fs::path p(path);
  auto has = [&](const char* name) { return fs::exists(p / name, ec); };
  if (has("rig.yaml")) return std::string("rig_sequence");
  if (has("rgb.txt") || has("depth.txt")) return std::string("tum");
  if (has("cam.info.txt")) return std::string("apc");
  if (fs::is_directory(p / "image", ec) && fs::is_directory(p / "depth", ec)) {
    return std::string("icl");
  }
  for (const fs::directory_entry& e : fs::directory_iterator(p, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("frame-", 0) == 0 &&
        name.find(".color.") != std::string::npos) {
      return std::string("frame_folder");
    }
  }
  return InvalidArgumentError(
      path +
      ": not a known dataset folder (looked for rig.yaml [rig "
      "sequence], rgb.txt [TUM], cam.info.txt [APC], image/ + depth/ "
      "[ICL/Open3D], frame-NNNNNN.color.png [7-Scenes/SUN3D])");
}

StatusOr<std::unique_ptr<DatasetReader>> OpenDataset(
    const std::string& path, const DatasetOptions& options,
    const std::string& format) {
  std::string fmt = format;
  if (fmt.empty() || fmt == "auto") {
    RIR_ASSIGN_OR_RETURN(fmt, DetectDatasetFormat(path));
  } else {
    std::error_code ec;
    if (!fs::is_directory(path, ec)) {
      return NotFoundError(path + ": no such dataset folder");
    }
  }
  if (fmt == "rig_sequence") return OpenRigSequence(path, options);
  if (fmt == "tum") return OpenTumRgbd(path, options);
  if (fmt == "frame_folder") return OpenFrameFolder(path, options);
  if (fmt == "apc") return OpenApc(path, options);
  if (fmt == "icl") return OpenIcl(path, options);
  return InvalidArgumentError("unknown dataset format '" + fmt +
                              "' (known: auto, rig_sequence, tum, "
                              "frame_folder, apc, icl)");
}

}  // namespace rir
