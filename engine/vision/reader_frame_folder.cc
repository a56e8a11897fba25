// Reader of 7-Scenes / 3DMatch / SUN3D frame folders:
//   frame-NNNNNN.color.png (8-bit RGB), frame-NNNNNN.depth.png (uint16 mm,
//   0 or 65535 = invalid), frame-NNNNNN.pose.txt (4x4 camera-to-world, m),
//   camera-intrinsics.txt (3x3) in the folder or its parent (3DMatch keeps
//   it beside fragment folders).
// Frame numbers need not start at 0; the timestamp is number / 30 s.
#include <cmath>
#include <filesystem>

#include "engine/vision/dataset.h"
#include "engine/vision/image_io.h"
#include "engine/vision/trajectory_io.h"

namespace rir {
namespace {
namespace fs = std::filesystem;

constexpr int kInvalidDepth = 65535;  // 7-Scenes' marker of missing depth

class FrameFolderReader : public DatasetReader {
 public:
  std::string format() const override { return "frame_folder"; }

  Status Open(const std::string& path, const DatasetOptions& options) {
    path_ = path;
    std::error_code ec;
    if (!fs::is_directory(path, ec)) {
      return NotFoundError(path + ": no such frame folder");
    }
    color_ = ListNumberedFiles(path, "frame-", ".color.png");
    if (color_.empty())
      color_ = ListNumberedFiles(path, "frame-", ".color.jpg");
    if (color_.empty()) {
      return InvalidArgumentError(path +
                                  ": the sequence is empty (no "
                                  "frame-NNNNNN.color.png files)");
    }
    std::string intrinsics = path + "/camera-intrinsics.txt";
    if (!fs::exists(intrinsics, ec)) {
      fs::path folder = fs::absolute(path, ec).lexically_normal();
      if (folder.filename().empty()) folder = folder.parent_path();
      const std::string parent =
          (folder.parent_path() / "camera-intrinsics.txt").string();
      if (!fs::exists(parent, ec)) {
        return NotFoundError(intrinsics + ": missing (also looked for " +
                             parent + ")");
      }
      intrinsics = parent;
    }
    RIR_ASSIGN_OR_RETURN(Eigen::MatrixXd k, ReadMatrixFile(intrinsics, 3, 3));
    RIR_ASSIGN_OR_RETURN(cv::Mat first, ReadColorImage(color_[0].path));
    std::vector<double> stamps;
    for (const NumberedFile& f : color_) {
      stamps.push_back(static_cast<double>(f.number) / 30.0);
      const std::string pose_path = Stem(f) + ".pose.txt";
      std::optional<Rigid3d> pose;
      if (fs::exists(pose_path, ec)) {
        RIR_ASSIGN_OR_RETURN(Eigen::MatrixXd m,
                             ReadMatrixFile(pose_path, 4, 4));
        // Non-finite entries mark frames the dataset could not track.
        if (m.allFinite()) {
          RIR_ASSIGN_OR_RETURN(Rigid3d p,
                               PoseFromMatrix(Eigen::Matrix4d(m), pose_path));
          pose = p;
          ground_truth_.poses = true;
        }
      }
      poses_.push_back(pose);
    }
    return Finish(
        OneCameraRig(Eigen::Matrix3d(k), first.cols, first.rows, 1000.0),
        stamps, options);
  }

 protected:
  std::optional<Rigid3d> DatasetWorldFromBase(int64_t index) const override {
    return poses_[index];
  }

  StatusOr<RigFrame> ReadDatasetFrame(int64_t index) const override {
    const NumberedFile& f = color_[index];
    const Camera& cam = rig().cameras[0];
    const ImageSize size{cam.width, cam.height};
    RigFrame frame;
    RgbdImage image;
    RIR_ASSIGN_OR_RETURN(image.color, ReadColorImage(f.path, size));
    RIR_ASSIGN_OR_RETURN(
        image.depth,
        ReadDepthImage(Stem(f) + ".depth.png", 1000.0, size, kInvalidDepth));
    frame.images.push_back(std::move(image));
    frame.world_from_base = poses_[index];
    frame.world_from_camera.push_back(poses_[index]);
    frame.labels.push_back(std::nullopt);
    return frame;
  }

 private:
  static std::string Stem(const NumberedFile& f) {
    return f.path.substr(0, f.path.rfind(".color."));
  }

  std::vector<NumberedFile> color_;
  std::vector<std::optional<Rigid3d>> poses_;
};

}  // namespace

StatusOr<std::unique_ptr<DatasetReader>> OpenFrameFolder(
    const std::string& path, const DatasetOptions& options) {
  return MakeOpenedReader<FrameFolderReader>(path, options);
}

}  // namespace rir
