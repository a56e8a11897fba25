// Reader of TUM RGB-D sequences:
//   rgb.txt / depth.txt   "timestamp filename" lines, '#' comments
//   groundtruth.txt       optional TUM trajectory (world_from_camera)
//   camera-intrinsics.txt optional 3x3; default fx = fy = 525,
//                         cx = 319.5, cy = 239.5 (TUM's ROS default)
// Each rgb image is paired with the nearest depth image within 20 ms (as
// TUM's associate.py); depth is uint16 / 5000 = metres. The ground-truth
// pose is interpolated at the rgb timestamp (none further than 50 ms from
// both neighbours).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/reader_base.h"
#include "engine/vision/io/trajectory_io.h"

namespace rir {
namespace {
namespace fs = std::filesystem;

constexpr double kMaxAssociationGapS = 0.02;
constexpr double kMaxPoseGapS = 0.05;

struct StampedFile {
  double timestamp_s = 0;
  std::string path;
};

StatusOr<std::vector<StampedFile>> ReadFileList(const std::string& dir,
                                                const std::string& name) {
  const std::string file = dir + "/" + name;
  StatusOr<std::string> text = ReadTextFile(file);
  if (!text.ok()) {
    return NotFoundError(file + ": missing " + name +
                         " (\"timestamp filename\" lines)");
  }
  std::vector<StampedFile> list;
  std::istringstream is(*text);
  std::string line;
  for (int line_no = 1; std::getline(is, line); ++line_no) {
    const size_t start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#') continue;
    std::istringstream ls(line);
    StampedFile f;
    std::string rel;
    const std::string where = file + ":" + std::to_string(line_no) + ": ";
    if (!(ls >> f.timestamp_s >> rel) || !std::isfinite(f.timestamp_s)) {
      return InvalidArgumentError(where + "expected \"timestamp filename\"");
    }
    if (!list.empty() && !(f.timestamp_s > list.back().timestamp_s)) {
      return InvalidArgumentError(
          where + "timestamp " + std::to_string(f.timestamp_s) +
          " is not after the previous one; timestamps must increase "
          "strictly");
    }
    f.path = dir + "/" + rel;
    list.push_back(f);
  }
  return list;
}

class TumReader : public OneCameraReader {
 public:
  std::string format() const override { return "tum"; }

  Status Open(const std::string& path, const DatasetOptions& options) {
    RIR_RETURN_IF_ERROR(OpenFolder(path, options, "TUM sequence folder"));
    std::error_code ec;
    RIR_ASSIGN_OR_RETURN(std::vector<StampedFile> rgb,
                         ReadFileList(path, "rgb.txt"));
    RIR_ASSIGN_OR_RETURN(std::vector<StampedFile> depth,
                         ReadFileList(path, "depth.txt"));
    std::vector<double> stamps;
    for (const StampedFile& c : rgb) {
      auto it = std::lower_bound(
          depth.begin(), depth.end(), c.timestamp_s,
          [](const StampedFile& d, double t) { return d.timestamp_s < t; });
      const StampedFile* best = nullptr;
      if (it != depth.end()) best = &*it;
      if (it != depth.begin()) {
        const StampedFile* prev = &*(it - 1);
        if (!best || c.timestamp_s - prev->timestamp_s <
                         best->timestamp_s - c.timestamp_s) {
          best = prev;
        }
      }
      if (!best ||
          std::abs(best->timestamp_s - c.timestamp_s) > kMaxAssociationGapS) {
        continue;
      }
      pairs_.push_back({c.path, best->path});
      stamps.push_back(c.timestamp_s);
    }
    if (!rgb.empty() && pairs_.empty()) {
      return InvalidArgumentError(path +
                                  ": no rgb image has a depth image within "
                                  "20 ms");
    }
    if (fs::exists(path + "/groundtruth.txt", ec)) {
      RIR_ASSIGN_OR_RETURN(Trajectory gt,
                           ReadTumTrajectory(path + "/groundtruth.txt"));
      for (double t : stamps) poses_.push_back(gt.Interpolate(t, kMaxPoseGapS));
      ground_truth_.poses = !gt.entries.empty();
    } else {
      poses_.assign(stamps.size(), std::nullopt);
    }
    RIR_ASSIGN_OR_RETURN(Eigen::Matrix3d k,
                         ReadOptionalIntrinsics(DefaultKinectIntrinsics()));
    int width = 640, height = 480;
    if (!pairs_.empty()) {
      RIR_ASSIGN_OR_RETURN(cv::Mat first, ReadColorImage(pairs_[0].color));
      width = first.cols;
      height = first.rows;
    }
    return Finish(OneCameraRig(k, width, height, 5000.0), stamps, options);
  }

 protected:
  StatusOr<RigFrame> ReadDatasetFrame(int64_t index) const override {
    const ImageSize size = CameraSize();
    RgbdImage image;
    RIR_ASSIGN_OR_RETURN(image.color,
                         ReadColorImage(pairs_[index].color, size));
    RIR_ASSIGN_OR_RETURN(image.depth,
                         ReadDepthImage(pairs_[index].depth, 5000.0, size));
    return OneCameraFrame(index, std::move(image));
  }

 private:
  struct Pair {
    std::string color, depth;
  };
  std::vector<Pair> pairs_;
};

}  // namespace

StatusOr<std::unique_ptr<DatasetReader>> OpenTumRgbd(
    const std::string& path, const DatasetOptions& options) {
  return MakeOpenedReader<TumReader>(path, options);
}

}  // namespace rir
