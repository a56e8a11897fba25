// Reader of ICL-NUIM / Open3D reconstruction-system folders:
//   image/NNNNN.jpg|png   colour, depth/NNNNN.png uint16 millimetres
//   camera-intrinsics.txt optional 3x3; default fx = fy = 525,
//                         cx = 319.5, cy = 239.5 (what Open3D uses)
//   *.log                 optional Open3D trajectory; its entry with id i
//                         is the camera-to-world pose of the i-th image
// Frames are the images sorted by number; timestamp = position / 30 s.
#include <filesystem>
#include <map>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/reader_base.h"
#include "engine/vision/io/trajectory_io.h"

namespace rir {
namespace {
namespace fs = std::filesystem;

class IclReader : public OneCameraReader {
 public:
  std::string format() const override { return "icl"; }

  Status Open(const std::string& path, const DatasetOptions& options) {
    RIR_RETURN_IF_ERROR(OpenFolder(path, options, "ICL / Open3D folder"));
    std::error_code ec;
    if (!fs::is_directory(path + "/image", ec) ||
        !fs::is_directory(path + "/depth", ec)) {
      return NotFoundError(path + ": missing image/ or depth/ folder");
    }
    RIR_ASSIGN_OR_RETURN(color_,
                         ListFrameFiles(path + "/image", "", {".jpg", ".png"},
                                        "NNNNN.jpg or .png files"));
    std::map<int64_t, Rigid3d> log_poses;
    for (const fs::directory_entry& e : fs::directory_iterator(path, ec)) {
      if (e.path().extension() != ".log") continue;
      RIR_ASSIGN_OR_RETURN(std::vector<Open3dLogEntry> entries,
                           ReadOpen3dLog(e.path().string()));
      for (const Open3dLogEntry& entry : entries) {
        log_poses[entry.id0] = entry.pose;
      }
      ground_truth_.poses = !entries.empty();
      ground_truth_.note = e.path().filename().string() +
                           ": an Open3D trajectory (a reconstruction, not "
                           "necessarily ground truth)";
      break;
    }
    std::vector<double> stamps;
    for (size_t i = 0; i < color_.size(); ++i) {
      stamps.push_back(static_cast<double>(i) / 30.0);
      auto it = log_poses.find(static_cast<int64_t>(i));
      poses_.push_back(it == log_poses.end()
                           ? std::nullopt
                           : std::optional<Rigid3d>(it->second));
    }
    RIR_ASSIGN_OR_RETURN(Eigen::Matrix3d k,
                         ReadOptionalIntrinsics(DefaultKinectIntrinsics()));
    RIR_ASSIGN_OR_RETURN(cv::Mat first, ReadColorImage(color_[0].path));
    return Finish(OneCameraRig(k, first.cols, first.rows, 1000.0), stamps,
                  options);
  }

 protected:
  StatusOr<RigFrame> ReadDatasetFrame(int64_t index) const override {
    const ImageSize size = CameraSize();
    const std::string name = fs::path(color_[index].path).stem().string();
    RgbdImage image;
    RIR_ASSIGN_OR_RETURN(image.color, ReadColorImage(color_[index].path, size));
    RIR_ASSIGN_OR_RETURN(
        image.depth,
        ReadDepthImage(path_ + "/depth/" + name + ".png", 1000.0, size));
    return OneCameraFrame(index, std::move(image));
  }

 private:
  std::vector<NumberedFile> color_;
};

}  // namespace

StatusOr<std::unique_ptr<DatasetReader>> OpenIcl(
    const std::string& path, const DatasetOptions& options) {
  return MakeOpenedReader<IclReader>(path, options);
}

}  // namespace rir
