// Reader of our own rig sequence format (design §5, rig_sequence_writer.h).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <utility>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/reader_base.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/rig_sequence_writer.h"
#include "engine/vision/io/trajectory_io.h"

namespace rir {
namespace {
namespace fs = std::filesystem;

// "" when `file` is a complete PNG (PngEndProblem), else what is wrong.
// Reads 8 bytes: a file cut short (a writer that died, a partial copy)
// loses its end chunk.
std::string FileEndProblem(const std::string& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::error_code(errno, std::generic_category()).message();
  struct stat st {};
  char tail[8];
  std::string problem;
  if (::fstat(fd, &st) != 0 || st.st_size == 0) {
    problem = "empty file";
  } else {
    const ssize_t got =
        st.st_size < 8 ? 0 : ::pread(fd, tail, 8, st.st_size - 8);
    problem = PngEndProblem(tail, got == 8 ? 8 : 0,
                            static_cast<uint64_t>(st.st_size));
  }
  ::close(fd);
  return problem;
}

class RigSequenceReader : public FolderReader {
 public:
  std::string format() const override { return "rig_sequence"; }

  Status Open(const std::string& path, const DatasetOptions& options) {
    RIR_RETURN_IF_ERROR(OpenFolder(path, options, "rig sequence folder"));
    std::error_code ec;
    if (fs::exists(fs::path(path) / kUnfinishedMarker, ec)) {
      return FailedPreconditionError(
          path + ": an unfinished rig sequence (it holds " + kUnfinishedMarker +
          "): its writer stopped before completing it; write it again");
    }
    RIR_ASSIGN_OR_RETURN(full_rig_, ReadRigYaml(path + "/rig.yaml"));
    if (fs::exists(path + "/rig_groundtruth.yaml", ec)) {
      RIR_ASSIGN_OR_RETURN(Rig true_rig,
                           ReadRigYaml(path + "/rig_groundtruth.yaml"));
      if (true_rig.cameras.size() != full_rig_.cameras.size()) {
        return InvalidArgumentError(path + "/rig_groundtruth.yaml: has " +
                                    std::to_string(true_rig.cameras.size()) +
                                    " cameras, rig.yaml " +
                                    std::to_string(full_rig_.cameras.size()));
      }
      true_rig_ = true_rig;
      full_true_rig_ = true_rig;
      ground_truth_.true_rig = true;
    }
    std::vector<double> stamps;
    RIR_RETURN_IF_ERROR(ReadFramesTxt(path + "/frames.txt", &stamps));
    RIR_RETURN_IF_ERROR(CheckImageFilesExist());
    if (fs::exists(path + "/groundtruth.txt", ec)) {
      RIR_ASSIGN_OR_RETURN(Trajectory gt,
                           ReadTumTrajectory(path + "/groundtruth.txt"));
      for (const Trajectory::Entry& e : gt.entries) {
        poses_[std::llround(e.timestamp_s * 1e6)] = e.pose;
      }
      ground_truth_.poses = !poses_.empty();
    }
    ground_truth_.labels = fs::is_directory(path + "/labels", ec);
    if (fs::exists(path + "/instances.yaml", ec)) {
      RIR_ASSIGN_OR_RETURN(instances_,
                           ReadInstanceTable(path + "/instances.yaml"));
      ground_truth_.instances = true;
    }
    return Finish(full_rig_, stamps, options);
  }

 protected:
  std::optional<Rigid3d> DatasetWorldFromBase(int64_t index) const override {
    auto pose = poses_.find(std::llround(stamps_[index] * 1e6));
    if (pose == poses_.end()) return std::nullopt;
    return pose->second;
  }

  StatusOr<RigFrame> ReadDatasetFrame(int64_t index) const override {
    RigFrame frame;
    const std::string stem = TickFileStem(ticks_[index]) + ".png";
    const Rig& geometry = full_true_rig_ ? *full_true_rig_ : full_rig_;
    frame.world_from_base = DatasetWorldFromBase(index);
    for (size_t c = 0; c < full_rig_.cameras.size(); ++c) {
      const Camera& cam = full_rig_.cameras[c];
      const ImageSize size{cam.width, cam.height};
      const std::string dir = path_ + "/" + cam.name;
      RgbdImage image;
      image.camera_index = static_cast<int>(c);
      RIR_ASSIGN_OR_RETURN(image.color,
                           ReadColorImage(dir + "/color/" + stem, size));
      RIR_ASSIGN_OR_RETURN(image.depth,
                           ReadDepthImage(dir + "/depth/" + stem,
                                          full_rig_.depth_png_scale, size));
      frame.images.push_back(std::move(image));
      frame.world_from_camera.push_back(
          frame.world_from_base
              ? std::optional<Rigid3d>(*frame.world_from_base *
                                       geometry.cameras[c].base_from_camera)
              : std::nullopt);
      std::optional<LabelMap> labels;
      const std::string label_path = path_ + "/labels/" + cam.name + "/" + stem;
      if (ReadsLabels(label_path)) {
        RIR_ASSIGN_OR_RETURN(cv::Mat ids, ReadLabelImage(label_path, size));
        labels = LabelMap{ids};
      }
      frame.labels.push_back(std::move(labels));
    }
    return frame;
  }

 private:
  // Every tick of frames.txt has its colour and depth file for every camera,
  // whole (it ends with PNG's end chunk: an 8-byte read each; ReadFrame
  // decodes them). A folder
  // without any camera image folder is an image-less truth folder
  // (sim/WriteGroundTruth), whose readers never read a frame.
  Status CheckImageFilesExist() const {
    bool has_images = false;
    for (const Camera& cam : full_rig_.cameras) {
      std::error_code ec;
      has_images = has_images ||
                   fs::exists(path_ + "/" + cam.name + "/color", ec) ||
                   fs::exists(path_ + "/" + cam.name + "/depth", ec);
    }
    if (!has_images) return Status::Ok();
    for (size_t i = 0; i < ticks_.size(); ++i) {
      const std::string stem = TickFileStem(ticks_[i]) + ".png";
      for (const Camera& cam : full_rig_.cameras) {
        for (const char* kind : {"/color/", "/depth/"}) {
          const std::string file = path_ + "/" + cam.name + kind + stem;
          std::error_code ec;
          const fs::file_status st = fs::status(file, ec);
          std::string problem;
          if (st.type() == fs::file_type::not_found) {
            problem = "no such file";
          } else if (ec) {
            problem = ec.message();
          } else if (!fs::is_regular_file(st)) {
            problem = "not a regular file";
          } else {
            problem = FileEndProblem(file);
          }
          if (!problem.empty()) {
            return DataLossError(file + ": " + problem + " (frames.txt line " +
                                 std::to_string(lines_[i]) + " lists tick " +
                                 std::to_string(ticks_[i]) + ")");
          }
        }
      }
    }
    return Status::Ok();
  }

  Status ReadFramesTxt(const std::string& file, std::vector<double>* stamps) {
    StatusOr<std::string> text = ReadTextFile(file);
    if (!text.ok()) {
      return NotFoundError(file +
                           ": missing frames.txt (one line per tick: "
                           "\"tick timestamp_s\")");
    }
    RIR_ASSIGN_OR_RETURN(FrameStamps frames, ParseFramesTxt(*text, file));
    ticks_ = std::move(frames.ticks);
    lines_ = std::move(frames.lines);
    *stamps = std::move(frames.stamps_s);
    stamps_ = *stamps;
    return Status::Ok();
  }

  Rig full_rig_;
  std::optional<Rig> full_true_rig_;
  std::vector<int64_t> ticks_;
  std::vector<int> lines_;  // frames.txt line of each tick
  std::vector<double> stamps_;
  std::map<long long, Rigid3d> poses_;  // by timestamp in microseconds
};

}  // namespace

StatusOr<std::unique_ptr<DatasetReader>> OpenRigSequence(
    const std::string& path, const DatasetOptions& options) {
  return MakeOpenedReader<RigSequenceReader>(path, options);
}

}  // namespace rir
