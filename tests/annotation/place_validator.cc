#include "tests/annotation/place_validator.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <set>
#include <sstream>

namespace rir::testing {
namespace {

namespace fs = std::filesystem;

struct CameraSize {
  int width = 0, height = 0;
};

class Checker {
 public:
  explicit Checker(const std::string& dir) : dir_(dir) {}

  std::vector<std::string> Run(const PlaceCheckOptions& options) {
    YAML::Node manifest;
    try {
      manifest = YAML::LoadFile((dir_ / "place.yaml").string());
    } catch (const std::exception& e) {
      Problem("place.yaml", std::string("cannot read: ") + e.what());
      return problems_;
    }
    if (manifest["format"].as<std::string>("") != "rir.place") {
      Problem("place.yaml", "format is not 'rir.place'");
    }
    if (manifest["format_version"].as<int>(0) != 2) {
      Problem("place.yaml", "format_version is not 2");
    }
    if (manifest["sequence"] &&
        !fs::is_directory(manifest["sequence"].as<std::string>(""))) {
      Problem("place.yaml", "sequence: '" +
                                manifest["sequence"].as<std::string>("") +
                                "' is not a folder");
    }
    if (!manifest["entries"].IsSequence()) {
      Problem("place.yaml", "entries is not a list");
      return problems_;
    }
    for (const YAML::Node& e : manifest["entries"]) CheckEntry(e);
    for (const std::string& name : options.required) {
      if (!entries_.count(name)) {
        Problem("place.yaml", "no entry '" + name + "'");
      }
    }
    // Order matters: rig and instances first, the files that use them next.
    if (entries_.count("rig")) CheckRig(entries_["rig"]);
    if (entries_.count("instances")) CheckInstances(entries_["instances"]);
    if (entries_.count("trajectory")) CheckTrajectory(entries_["trajectory"]);
    if (entries_.count("annotations"))
      CheckAnnotations(entries_["annotations"]);
    if (entries_.count("labels")) CheckLabels(entries_["labels"]);
    if (entries_.count("local_to_global")) {
      CheckLocalToGlobal(entries_["local_to_global"]);
    }
    if (entries_.count("sfm")) {
      for (const char* f :
           {"trajectory.txt", "rig.yaml", "cloud.ply", "report.json"}) {
        if (!fs::is_regular_file(Path(entries_["sfm"]) / f)) {
          Problem(entries_["sfm"]["path"].as<std::string>() + "/" + f,
                  "missing");
        }
      }
    }
    CheckPlaceModel();
    if (entries_.count("top_view") &&
        cv::imread(Path(entries_["top_view"]).string()).empty()) {
      Problem(Rel(entries_["top_view"]), "not a readable image");
    }
    return problems_;
  }

 private:
  void Problem(const std::string& file, const std::string& what) {
    problems_.push_back(file + ": " + what);
  }
  std::string Rel(const YAML::Node& e) { return e["path"].as<std::string>(); }
  fs::path Path(const YAML::Node& e) { return dir_ / Rel(e); }

  void CheckEntry(const YAML::Node& e) {
    const std::string name = e["name"].as<std::string>("");
    const std::string path = e["path"].as<std::string>("");
    const std::string kind = e["kind"].as<std::string>("");
    const std::string where = "place.yaml entry '" + name + "'";
    if (name.empty() || path.empty() || e["what"].as<std::string>("").empty()) {
      Problem(where, "needs name, path and what");
      return;
    }
    const fs::path rel(path);
    if (rel.is_absolute() || path.find("..") != std::string::npos) {
      Problem(where, "path '" + path + "' is not inside the place");
      return;
    }
    if (kind != "file" && kind != "dir") {
      Problem(where, "kind '" + kind + "' is not file or dir");
      return;
    }
    const fs::path full = dir_ / rel;
    if (kind == "file" ? !fs::is_regular_file(full) : !fs::is_directory(full)) {
      Problem(path, "listed in place.yaml as a " + kind + ", not on disk");
      return;
    }
    if (entries_.count(name)) Problem(where, "listed twice");
    entries_[name] = e;
  }

  void CheckCount(const YAML::Node& e, int64_t found, const std::string& of) {
    if (e["count"] && e["count"].as<int64_t>() != found) {
      Problem(Rel(e), "place.yaml says " + e["count"].as<std::string>() + " " +
                          of + ", found " + std::to_string(found));
    }
  }

  void CheckRig(const YAML::Node& e) {
    try {
      const YAML::Node rig = YAML::LoadFile(Path(e).string());
      for (const YAML::Node& cam : rig["cameras"]) {
        for (const char* key : {"fx", "fy", "cx", "cy"}) {
          if (!(cam[key].as<double>() > 0.0)) {
            Problem(Rel(e), std::string(key) + " <= 0");
          }
        }
        cameras_[cam["name"].as<std::string>()] = {cam["width"].as<int>(),
                                                   cam["height"].as<int>()};
      }
    } catch (const std::exception& ex) {
      Problem(Rel(e), std::string("bad rig: ") + ex.what());
    }
    if (cameras_.empty()) Problem(Rel(e), "no cameras");
  }

  void CheckInstances(const YAML::Node& e) {
    try {
      const YAML::Node table = YAML::LoadFile(Path(e).string());
      for (const YAML::Node& inst : table["instances"]) {
        const int id = inst["id"].as<int>();
        if (id < 1 || !instances_.insert(id).second) {
          Problem(Rel(e), "id " + std::to_string(id) + " < 1 or repeated");
        }
        if (inst["category"].as<std::string>("").empty()) {
          Problem(Rel(e), "id " + std::to_string(id) + " has no category");
        }
      }
    } catch (const std::exception& ex) {
      Problem(Rel(e), std::string("bad instance table: ") + ex.what());
    }
    if (instances_.empty()) Problem(Rel(e), "no instances");
  }

  // The first `n` bytes of a file ("" when unreadable).
  static std::string Head(const fs::path& path, size_t n) {
    std::ifstream in(path, std::ios::binary);
    std::string head(n, '\0');
    in.read(head.data(), static_cast<std::streamsize>(n));
    head.resize(static_cast<size_t>(in.gcount()));
    return head;
  }

  // The place model (paper §5) by its formats' own markers: OctoMap's .bt
  // header, a binary PLY whose vertex count is the entry's count, a
  // keyframe folder that is a rig sequence, a versioned object library.
  void CheckPlaceModel() {
    if (entries_.count("background")) {
      const YAML::Node& e = entries_["background"];
      if (Head(Path(e), 28) != "# Octomap OcTree binary file") {
        Problem(Rel(e), "not an OctoMap .bt file (no OctoMap header)");
      }
    }
    if (entries_.count("background_labels") &&
        fs::file_size(Path(entries_["background_labels"])) < 16) {
      Problem(Rel(entries_["background_labels"]), "shorter than a header");
    }
    if (entries_.count("cloud")) {
      const YAML::Node& e = entries_["cloud"];
      const std::string head = Head(Path(e), 4096);
      const size_t at = head.find("element vertex ");
      if (head.rfind("ply\nformat binary_little_endian 1.0\n", 0) != 0 ||
          at == std::string::npos) {
        Problem(Rel(e), "not a binary little-endian PLY with vertices");
      } else if (e["count"] &&
                 std::stoll(head.substr(at + 15)) != e["count"].as<int64_t>()) {
        Problem(Rel(e), "vertex count is not place.yaml's count");
      }
    }
    if (entries_.count("keyframes")) {
      const fs::path dir = Path(entries_["keyframes"]);
      for (const char* f : {"frames.txt", "rig.yaml", "groundtruth.txt",
                            "keyframes.yaml", "instances.yaml"}) {
        if (!fs::is_regular_file(dir / f)) {
          Problem(Rel(entries_["keyframes"]) + "/" + f, "missing");
        }
      }
    }
    if (entries_.count("objects")) {
      const fs::path dir = Path(entries_["objects"]);
      try {
        const YAML::Node lib = YAML::LoadFile((dir / "library.yaml").string());
        if (lib["format"].as<std::string>("") != "rir.object_library") {
          Problem(Rel(entries_["objects"]) + "/library.yaml",
                  "format is not rir.object_library");
        }
      } catch (const YAML::Exception& ex) {
        Problem(Rel(entries_["objects"]) + "/library.yaml", ex.what());
      }
      if (!fs::is_regular_file(dir / "clusters.bin")) {
        Problem(Rel(entries_["objects"]) + "/clusters.bin", "missing");
      }
    }
  }

  void CheckTrajectory(const YAML::Node& e) {
    std::ifstream in(Path(e));
    std::string line;
    int64_t poses = 0, line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      if (line.empty() || line[0] == '#') continue;
      std::istringstream s(line);
      double v[8];
      int n = 0;
      while (n < 8 && (s >> v[n])) ++n;
      const double qn =
          std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
      if (n != 8 || std::abs(qn - 1.0) > 1e-3) {
        Problem(Rel(e) + ":" + std::to_string(line_no),
                "not 'timestamp tx ty tz qx qy qz qw' with a unit quaternion");
      }
      ++poses;
    }
    if (poses == 0) Problem(Rel(e), "no poses");
    CheckCount(e, poses, "poses");
  }

  // Files <camera>/NNNNNN.<ext> under the entry's folder.
  std::vector<std::pair<std::string, fs::path>> Numbered(
      const YAML::Node& e, const std::string& ext) {
    std::vector<std::pair<std::string, fs::path>> out;
    const std::regex name("[0-9]{6}\\" + ext);
    for (const auto& f : fs::recursive_directory_iterator(Path(e))) {
      if (!f.is_regular_file() || f.path().extension() != ext) continue;
      const std::string camera = f.path().parent_path().filename().string();
      if (!std::regex_match(f.path().filename().string(), name) ||
          !cameras_.count(camera)) {
        if (f.path().filename() != "coco.json") {
          Problem(fs::relative(f.path(), dir_).string(),
                  "not <camera of rig.yaml>/NNNNNN" + ext);
        }
        continue;
      }
      out.emplace_back(camera, f.path());
    }
    return out;
  }

  void CheckAnnotations(const YAML::Node& e) {
    const auto files = Numbered(e, ".json");
    for (const auto& [camera, path] : files) {
      const std::string rel = fs::relative(path, dir_).string();
      try {
        std::ifstream in(path);
        const nlohmann::json doc = nlohmann::json::parse(in);
        const CameraSize size = cameras_[camera];
        if (doc.at("imageWidth") != size.width ||
            doc.at("imageHeight") != size.height) {
          Problem(rel, "image size differs from camera " + camera);
        }
        for (const auto& shape : doc.at("shapes")) {
          if (shape.at("label").get<std::string>().empty() ||
              shape.at("points").size() < 3) {
            Problem(rel, "a shape without label or with < 3 points");
          }
          for (const auto& pt : shape.at("points")) {
            const double x = pt.at(0), y = pt.at(1);
            if (x < 0 || y < 0 || x > size.width || y > size.height) {
              Problem(rel, "a point outside the image");
              break;
            }
          }
        }
      } catch (const std::exception& ex) {
        Problem(rel, std::string("bad LabelMe JSON: ") + ex.what());
      }
    }
    if (files.empty()) Problem(Rel(e), "no annotations");
    CheckCount(e, static_cast<int64_t>(files.size()), "annotated images");
  }

  void CheckLabels(const YAML::Node& e) {
    const auto files = Numbered(e, ".png");
    int64_t labelled = 0;
    for (const auto& [camera, path] : files) {
      const std::string rel = fs::relative(path, dir_).string();
      const cv::Mat ids = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
      const CameraSize size = cameras_[camera];
      if (ids.empty() || ids.type() != CV_16UC1) {
        Problem(rel, "not a 16-bit one-channel PNG");
        continue;
      }
      if (ids.cols != size.width || ids.rows != size.height) {
        Problem(rel, "size differs from camera " + camera);
      }
      std::set<int> unknown;
      for (int r = 0; r < ids.rows; ++r) {
        for (int c = 0; c < ids.cols; ++c) {
          const int id = ids.at<uint16_t>(r, c);
          labelled += id != 0;
          if (id != 0 && !instances_.count(id)) unknown.insert(id);
        }
      }
      if (!unknown.empty()) {
        Problem(rel, "id " + std::to_string(*unknown.begin()) +
                         " is not in instances.yaml");
      }
    }
    if (files.empty()) Problem(Rel(e), "no label maps");
    if (!files.empty() && labelled == 0) Problem(Rel(e), "no labelled pixel");
    CheckCount(e, static_cast<int64_t>(files.size()), "label maps");
  }

  void CheckLocalToGlobal(const YAML::Node& e) {
    try {
      const YAML::Node doc = YAML::LoadFile(Path(e).string());
      for (const YAML::Node& image : doc["images"]) {
        for (const auto& kv : image["local_to_global"]) {
          if (!instances_.count(kv.second.as<int>())) {
            Problem(Rel(e), "global id " + kv.second.as<std::string>() +
                                " is not in instances.yaml");
          }
        }
      }
    } catch (const std::exception& ex) {
      Problem(Rel(e), std::string("bad file: ") + ex.what());
    }
  }

  fs::path dir_;
  std::vector<std::string> problems_;
  std::map<std::string, YAML::Node> entries_;
  std::map<std::string, CameraSize> cameras_;
  std::set<int> instances_;
};

}  // namespace

std::vector<std::string> ValidatePlaceDirectory(
    const std::string& dir, const PlaceCheckOptions& options) {
  return Checker(dir).Run(options);
}

}  // namespace rir::testing
