// Reader of Princeton APC 2016 scenes (apc-vision-toolbox layout):
//   cam.info.txt   objects, colour/depth intrinsics, depth-to-colour
//                  extrinsic, bin-to-world, one 4x4 camera-to-world per frame
//   frame-NNNNNN.color.png  8-bit RGB
//   frame-NNNNNN.depth.png  registered to colour, stored bit-rotated:
//                  d = ((s >> 3) | (s << 13)) & 0xFFFF, metres = d / 10000
//   segm/frame-NNNNNN.segm.png  8-bit, APC object index = value / 6
// Labels become instance ids 1..N in the order of the scene's object list,
// with an InstanceTable naming them. Timestamps are frame number / 30 s.
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "engine/vision/dataset.h"
#include "engine/vision/image_io.h"
#include "engine/vision/instance_io.h"
#include "engine/vision/trajectory_io.h"

namespace rir {
namespace {
namespace fs = std::filesystem;

// The APC 2016 object list; segm values / 6 index it from 1 (0 is the
// background). The scene's own object list is checked against it, so a
// wrong entry here fails loudly rather than mislabelling.
const char* const kApc2016Objects[] = {
    "barkely_hide_bones",
    "cherokee_easy_tee_shirt",
    "clorox_utility_brush",
    "cloud_b_plush_bear",
    "command_hooks",
    "cool_shot_glue_sticks",
    "crayola_24_ct",
    "creativity_chenille_stems",
    "dasani_water_bottle",
    "dove_beauty_bar",
    "dr_browns_bottle_brush",
    "easter_turtle_sippy_cup",
    "elmers_washable_no_run_school_glue",
    "expo_dry_erase_board_eraser",
    "fiskars_scissors_red",
    "fitness_gear_3lb_dumbbell",
    "folgers_classic_roast_coffee",
    "hanes_tube_socks",
    "i_am_a_bunny_book",
    "jane_eyre_dvd",
    "kleenex_paper_towels",
    "kleenex_tissue_box",
    "kyjen_squeakin_eggs_plush_puppies",
    "laugh_out_loud_joke_book",
    "oral_b_toothbrush_green",
    "oral_b_toothbrush_red",
    "peva_shower_curtain_liner",
    "platinum_pets_dog_bowl",
    "rawlings_baseball",
    "rolodex_jumbo_pencil_cup",
    "safety_first_outlet_plugs",
    "scotch_bubble_mailer",
    "scotch_duct_tape",
    "soft_white_lightbulb",
    "staples_index_cards",
    "ticonderoga_12_pencils",
    "up_glucose_bottle",
    "womens_knit_gloves",
    "woods_extension_cord",
};
constexpr int kNumApcObjects =
    sizeof(kApc2016Objects) / sizeof(kApc2016Objects[0]);
constexpr int kSegmStep = 6;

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

class ApcReader : public DatasetReader {
 public:
  std::string format() const override { return "apc"; }

  Status Open(const std::string& path, const DatasetOptions& options) {
    path_ = path;
    std::error_code ec;
    if (!fs::is_directory(path, ec)) {
      return NotFoundError(path + ": no such APC scene folder");
    }
    RIR_ASSIGN_OR_RETURN(info_, ParseCamInfo(path + "/cam.info.txt"));
    InstanceTable table;
    for (size_t i = 0; i < info_.objects.size(); ++i) {
      const std::string& name = info_.objects[i];
      int apc_index = 0;
      for (int k = 0; k < kNumApcObjects; ++k) {
        if (name == kApc2016Objects[k]) apc_index = k + 1;
      }
      if (apc_index == 0) {
        return InvalidArgumentError(path + "/cam.info.txt: object '" + name +
                                    "' is not an APC 2016 object");
      }
      InstanceInfo inst;
      inst.id = static_cast<int32_t>(i + 1);
      inst.category = name;
      inst.movable = true;
      inst.color_bgr = DefaultInstanceColor(inst.id);
      table.instances[inst.id] = inst;
      apc_to_instance_[apc_index] = inst.id;
    }
    instances_ = table;
    ground_truth_.instances = true;
    color_ = ListNumberedFiles(path, "frame-", ".color.png");
    if (color_.empty()) {
      return InvalidArgumentError(path +
                                  ": the sequence is empty (no "
                                  "frame-NNNNNN.color.png files)");
    }
    ground_truth_.labels = fs::is_directory(path + "/segm", ec);
    ground_truth_.poses = !info_.world_from_camera.empty();
    RIR_ASSIGN_OR_RETURN(cv::Mat first, ReadColorImage(color_[0].path));
    std::vector<double> stamps;
    for (const NumberedFile& f : color_) {
      stamps.push_back(static_cast<double>(f.number) / 30.0);
    }
    // Depth is registered to the colour camera: colour intrinsics apply.
    return Finish(OneCameraRig(info_.color_k, first.cols, first.rows, 10000.0),
                  stamps, options);
  }

 protected:
  std::optional<Rigid3d> DatasetWorldFromBase(int64_t index) const override {
    auto pose = info_.world_from_camera.find(color_[index].number);
    if (pose == info_.world_from_camera.end()) return std::nullopt;
    return pose->second;
  }

  StatusOr<RigFrame> ReadDatasetFrame(int64_t index) const override {
    const NumberedFile& f = color_[index];
    const std::string stem = f.path.substr(0, f.path.rfind(".color."));
    const Camera& cam = rig().cameras[0];
    const ImageSize size{cam.width, cam.height};
    RigFrame frame;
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
    frame.images.push_back(std::move(image));
    frame.world_from_base = DatasetWorldFromBase(index);
    frame.world_from_camera.push_back(frame.world_from_base);
    std::optional<LabelMap> labels;
    const std::string segm =
        path_ + "/segm/" + fs::path(stem).filename().string() + ".segm.png";
    std::error_code ec;
    if (ground_truth_.labels && fs::exists(segm, ec)) {
      RIR_ASSIGN_OR_RETURN(cv::Mat values, ReadLabelImage(segm, size));
      RIR_ASSIGN_OR_RETURN(cv::Mat ids, DecodeSegm(values, segm));
      labels = LabelMap{ids};
    }
    frame.labels.push_back(std::move(labels));
    return frame;
  }

 private:
  StatusOr<cv::Mat> DecodeSegm(const cv::Mat& values,
                               const std::string& file) const {
    cv::Mat ids(values.size(), CV_32SC1);
    for (int r = 0; r < values.rows; ++r) {
      const int32_t* in = values.ptr<int32_t>(r);
      int32_t* out = ids.ptr<int32_t>(r);
      for (int c = 0; c < values.cols; ++c) {
        if (in[c] == 0) {
          out[c] = 0;
          continue;
        }
        auto it = apc_to_instance_.find(in[c] / kSegmStep);
        if (in[c] % kSegmStep != 0 || it == apc_to_instance_.end()) {
          const int k = in[c] / kSegmStep;
          return InvalidArgumentError(
              file + ": label value " + std::to_string(in[c]) + " at (" +
              std::to_string(c) + ", " + std::to_string(r) +
              ") is not 6 x the APC index of an object of this scene (" +
              (k >= 1 && k <= kNumApcObjects && in[c] % kSegmStep == 0
                   ? std::string(kApc2016Objects[k - 1]) + " is not listed"
                   : std::string("no such index")) +
              ")");
        }
        out[c] = it->second;
      }
    }
    return ids;
  }

  CamInfo info_;
  std::vector<NumberedFile> color_;
  std::map<int, int32_t> apc_to_instance_;
};

}  // namespace

StatusOr<std::unique_ptr<DatasetReader>> OpenApc(
    const std::string& path, const DatasetOptions& options) {
  return MakeOpenedReader<ApcReader>(path, options);
}

}  // namespace rir
