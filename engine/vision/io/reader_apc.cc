// Reader of Princeton APC 2016 scenes (apc-vision-toolbox layout):
//   cam.info.txt   objects, colour/depth intrinsics, depth-to-colour
//                  extrinsic, bin-to-world, one 4x4 camera-to-world per frame
//   frame-NNNNNN.color.png  8-bit RGB
//   frame-NNNNNN.depth.png  registered to colour, stored bit-rotated:
//                  d = ((s >> 3) | (s << 13)) & 0xFFFF, metres = d / 10000
//   segm/frame-NNNNNN.segm.png  8-bit, APC object index = value / 6
// Labels become instance ids 1..N in the order of the scene's object list,
// with an InstanceTable naming them (decoding: apc_labels.h; only verified
// APC indices are known, so a scene with another object does not open).
// Timestamps are frame number / 30 s.
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "engine/vision/io/apc_labels.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/reader_base.h"
#include "engine/vision/io/trajectory_io.h"

namespace rir {
namespace {
namespace fs = std::filesystem;

struct CamInfo {
  std::vector<std::string> objects;
  Eigen::Matrix3d color_k;
  std::map<int64_t, Rigid3d> world_from_camera;  // by frame number
};

StatusOr<CamInfo> ParseCamInfo(const std::string& path) {
  RIR_ASSIGN_OR_RETURN(std::string text, ReadTextFile(path));
  std::vector<std::string> lines;
  std::istringstream is(text);
  for (std::string line; std::getline(is, line);) lines.push_back(line);
  CamInfo info;
  bool have_k = false;
  auto block = [&](size_t start, int rows, int cols,
                   const std::string& what) -> StatusOr<Eigen::MatrixXd> {
    std::string body;
    for (int r = 0; r < rows && start + r < lines.size(); ++r) {
      body += lines[start + r] + "\n";
    }
    return ParseMatrix(
        body, path + ":" + std::to_string(start + 1) + " (" + what + ")", rows,
        cols);
  };
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string& line = lines[i];
    if (line.rfind("# Objects:", 0) == 0) {
      const size_t open = line.find('['), close = line.rfind(']');
      if (open == std::string::npos || close == std::string::npos) {
        return InvalidArgumentError(path + ":" + std::to_string(i + 1) +
                                    ": expected # Objects: [\"name\", ...]");
      }
      std::string name;
      for (size_t k = open + 1; k < close; ++k) {
        const char c = line[k];
        if (c == ',') {
          if (!name.empty()) info.objects.push_back(name);
          name.clear();
        } else if (c != '"' && c != ' ') {
          name += c;
        }
      }
      if (!name.empty()) info.objects.push_back(name);
    } else if (line.rfind("# Color camera intrinsic matrix", 0) == 0) {
      RIR_ASSIGN_OR_RETURN(Eigen::MatrixXd k,
                           block(i + 1, 3, 3, "colour intrinsics"));
      info.color_k = k;
      have_k = true;
    } else if (line.rfind("# Camera-to-world", 0) == 0) {
      const size_t at = line.rfind("frame-");
      if (at == std::string::npos) {
        return InvalidArgumentError(path + ":" + std::to_string(i + 1) +
                                    ": pose header names no frame-NNNNNN");
      }
      const int64_t number = std::strtoll(line.c_str() + at + 6, nullptr, 10);
      RIR_ASSIGN_OR_RETURN(Eigen::MatrixXd m, block(i + 1, 4, 4, "pose"));
      RIR_ASSIGN_OR_RETURN(
          Rigid3d pose,
          PoseFromMatrix(Eigen::Matrix4d(m),
                         path + ":" + std::to_string(i + 2) + " (pose)"));
      info.world_from_camera[number] = pose;
    }
  }
  if (!have_k) {
    return InvalidArgumentError(path +
                                ": no '# Color camera intrinsic matrix'");
  }
  if (info.objects.empty()) {
    return InvalidArgumentError(path + ": no '# Objects: [...]' line");
  }
  return info;
}

class ApcReader : public OneCameraReader {
 public:
  std::string format() const override { return "apc"; }

  Status Open(const std::string& path, const DatasetOptions& options) {
    RIR_RETURN_IF_ERROR(OpenFolder(path, options, "APC scene folder"));
    std::error_code ec;
    RIR_ASSIGN_OR_RETURN(info_, ParseCamInfo(path + "/cam.info.txt"));
    RIR_ASSIGN_OR_RETURN(decoder_, ApcLabelDecoder::Create(
                                       info_.objects, path + "/cam.info.txt"));
    InstanceTable table;
    for (size_t i = 0; i < info_.objects.size(); ++i) {
      InstanceInfo inst;
      inst.id = static_cast<int32_t>(i + 1);
      inst.category = info_.objects[i];
      inst.movable = true;
      inst.color_bgr = DefaultInstanceColor(inst.id);
      table.instances[inst.id] = inst;
    }
    instances_ = table;
    ground_truth_.instances = true;
    RIR_ASSIGN_OR_RETURN(color_,
                         ListFrameFiles(path, "frame-", {".color.png"},
                                        "frame-NNNNNN.color.png files"));
    ground_truth_.labels = fs::is_directory(path + "/segm", ec);
    ground_truth_.poses = !info_.world_from_camera.empty();
    RIR_ASSIGN_OR_RETURN(cv::Mat first, ReadColorImage(color_[0].path));
    std::vector<double> stamps;
    for (const NumberedFile& f : color_) {
      stamps.push_back(static_cast<double>(f.number) / 30.0);
      auto pose = info_.world_from_camera.find(f.number);
      poses_.push_back(pose == info_.world_from_camera.end()
                           ? std::nullopt
                           : std::optional<Rigid3d>(pose->second));
    }
    // Depth is registered to the colour camera: colour intrinsics apply.
    return Finish(OneCameraRig(info_.color_k, first.cols, first.rows, 10000.0),
                  stamps, options);
  }

 protected:
  StatusOr<RigFrame> ReadDatasetFrame(int64_t index) const override {
    const NumberedFile& f = color_[index];
    const std::string stem = f.path.substr(0, f.path.rfind(".color."));
    const ImageSize size = CameraSize();
    RgbdImage image;
    RIR_ASSIGN_OR_RETURN(image.color, ReadColorImage(f.path, size));
    RIR_ASSIGN_OR_RETURN(cv::Mat stored,
                         ReadUint16Image(stem + ".depth.png", size));
    cv::Mat decoded(stored.size(), CV_16UC1);
    for (int r = 0; r < stored.rows; ++r) {
      const uint16_t* in = stored.ptr<uint16_t>(r);
      uint16_t* out = decoded.ptr<uint16_t>(r);
      for (int c = 0; c < stored.cols; ++c) {
        const uint32_t s = in[c];
        out[c] = static_cast<uint16_t>(((s >> 3) | (s << 13)) & 0xFFFF);
      }
    }
    image.depth = DepthToMetres(decoded, 10000.0);
    std::optional<LabelMap> labels;
    const std::string segm =
        path_ + "/segm/" + fs::path(stem).filename().string() + ".segm.png";
    if (ReadsLabels(segm)) {
      RIR_ASSIGN_OR_RETURN(cv::Mat values, ReadLabelImage(segm, size));
      RIR_ASSIGN_OR_RETURN(cv::Mat ids, decoder_->Decode(values, segm));
      labels = LabelMap{ids};
    }
    return OneCameraFrame(index, std::move(image), std::move(labels));
  }

 private:
  CamInfo info_;
  std::vector<NumberedFile> color_;
  std::optional<ApcLabelDecoder> decoder_;  // set by Open
};

}  // namespace

StatusOr<std::unique_ptr<DatasetReader>> OpenApc(
    const std::string& path, const DatasetOptions& options) {
  return MakeOpenedReader<ApcReader>(path, options);
}

}  // namespace rir
