// The demo place through graphs/train.yaml (SfM poses) yields a place
// directory that the rir-independent validator accepts; the validator in
// turn rejects directories with a missing, inconsistent or corrupt file.
// graphs/train_from_sfm.yaml on train.yaml's own sfm/ folder gives the same
// label maps and metrics without running SfM. Small and fast: 320x240,
// every 3rd frame of the demo scan.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>
#include <map>
#include <yaml-cpp/yaml.h>

#include "tests/test_files.h"
#include "tests/annotation/place_validator.h"

namespace rir::testing {
namespace {

namespace fs = std::filesystem;

std::string Joined(const std::vector<std::string>& problems) {
  std::string out;
  for (const std::string& p : problems) out += "\n  " + p;
  return out;
}

// `rir run GRAPH` with the args; the exit status, the log in `log`.
int RunGraph(const std::string& graph, const std::string& args,
             const fs::path& log) {
  const std::string cmd = std::string(RIR_ANNOT_BINARY) + " run " +
                          RIR_SOURCE_DIR + "/graphs/" + graph + " " + args +
                          " > " + log.string() + " 2>&1";
  return std::system(cmd.c_str());
}

bool Mentions(const std::vector<std::string>& problems,
              const std::string& text) {
  for (const std::string& p : problems) {
    if (p.find(text) != std::string::npos) return true;
  }
  return false;
}

class PlaceDirectoryTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() /
            ("rir_place_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    const std::string rir = RIR_ANNOT_BINARY;
    const std::string seq = (root_ / "seq").string();
    const std::string sim = rir + " sim demo --phase train --resolution " +
                            "320x240 --stride 3 --out " + seq + " > " +
                            (root_ / "sim.log").string() + " 2>&1";
    ASSERT_EQ(std::system(sim.c_str()), 0) << sim;
    const std::string run = rir + " run " + RIR_SOURCE_DIR +
                            "/graphs/train.yaml --set input=" + seq +
                            " --set output=" + (root_ / "place").string() +
                            " > " + (root_ / "run.log").string() + " 2>&1";
    ASSERT_EQ(std::system(run.c_str()), 0) << run;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  // A copy of the place to break.
  static fs::path Copy(const std::string& name) {
    const fs::path to = root_ / name;
    fs::remove_all(to);
    fs::copy(root_ / "place", to, fs::copy_options::recursive);
    return to;
  }

  static int RunPlace(const std::string& args, std::string* out);
  static fs::path root_;
};

fs::path PlaceDirectoryTest::root_;

// `rir place ARGS`; the exit status, stdout and stderr in `out`.
int PlaceDirectoryTest::RunPlace(const std::string& args, std::string* out) {
  static int n = 0;
  const fs::path log = root_ / ("place_cmd_" + std::to_string(n++) + ".log");
  const std::string cmd = std::string(RIR_ANNOT_BINARY) + " place " + args +
                          " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  *out = FileText(log);
  return status;
}

TEST_F(PlaceDirectoryTest, TrainGraphWritesAValidPlace) {
  const fs::path place = root_ / "place";
  const std::vector<std::string> problems = ValidatePlaceDirectory(
      place.string(),
      {{"rig", "trajectory", "selection", "annotations", "instances", "labels",
        "local_to_global", "sfm", "top_view", "keyframes", "background",
        "background_labels", "objects", "cloud"}});
  EXPECT_TRUE(problems.empty()) << Joined(problems);
  // Every training image of the 4-camera rig that SfM placed has a
  // propagated label map (frames between two poses a fast turn apart are
  // unplaced, kMaxTrajectoryTurnDeg; label_metrics.json counts them).
  int64_t maps = 0;
  for (const auto& f : fs::recursive_directory_iterator(place / "labels")) {
    maps += f.is_regular_file();
  }
  int64_t frames = 0;
  std::ifstream in(root_ / "seq" / "frames.txt");
  for (std::string line; std::getline(in, line);) {
    frames += !line.empty() && line[0] != '#';
  }
  const nlohmann::json metrics =
      nlohmann::json::parse(FileText(place / "label_metrics.json"));
  const int64_t unplaced = metrics["unplaced"]["frames"].get<int64_t>();
  EXPECT_LE(unplaced, frames / 5);
  EXPECT_EQ(maps, 4 * (frames - unplaced));
  // The web annotator's export finds the frames through place.yaml.
  const std::string bundle = (root_ / "bundle").string();
  const std::string cmd = std::string(RIR_ANNOT_BINARY) + " annotate export " +
                          place.string() + " --out " + bundle + " > " +
                          (root_ / "export.log").string() + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_FALSE(fs::is_empty(bundle));
}

// The SfM run's poses and rig read back (annotation/ReadSfm) instead of
// running SfM: every label map and the whole metric are those of
// train.yaml; a broken SfM folder stops the run naming the file.
TEST_F(PlaceDirectoryTest, TrainFromSfmReproducesTrainYaml) {
  const fs::path place = root_ / "place";
  const fs::path again = root_ / "from_sfm";
  const std::string args = "--set input=" + (root_ / "seq").string() +
                           " --set sfm=" + (place / "sfm").string() +
                           " --set output=" + again.string();
  ASSERT_EQ(RunGraph("train_from_sfm.yaml", args, root_ / "from_sfm.log"), 0)
      << FileText(root_ / "from_sfm.log");
  const auto problems = ValidatePlaceDirectory(
      again.string(), {{"rig", "trajectory", "selection", "annotations",
                        "instances", "labels", "local_to_global", "top_view"}});
  EXPECT_TRUE(problems.empty()) << Joined(problems);
  const auto metrics = [](const fs::path& dir) {
    return nlohmann::json::parse(FileText(dir / "label_metrics.json"));
  };
  EXPECT_EQ(metrics(again)["place"], metrics(place)["place"]);
  EXPECT_EQ(metrics(again)["images"], metrics(place)["images"]);
  // The same views in the same order. Coverage counts may differ by a
  // voxel: trajectory.txt keeps 9 decimals, and on the demo one of ~820k
  // fused points lands in the next 1 cm voxel.
  const auto views = [](const fs::path& dir) {
    std::vector<std::string> out;
    std::istringstream in(FileText(dir / "selection.yaml"));
    for (std::string line; std::getline(in, line);) {
      const size_t at = line.find("image: ");
      if (at != std::string::npos) out.push_back(line.substr(at, 19));
    }
    return out;
  };
  EXPECT_EQ(views(again), views(place));
  EXPECT_FALSE(views(place).empty());
  int64_t maps = 0;
  for (const auto& f : fs::recursive_directory_iterator(place / "labels")) {
    if (!f.is_regular_file()) continue;
    const fs::path rel = fs::relative(f.path(), place);
    ASSERT_TRUE(fs::exists(again / rel)) << rel;
    EXPECT_EQ(FileText(again / rel), FileText(f.path())) << rel;
    ++maps;
  }
  EXPECT_GT(maps, 0);

  const fs::path broken = root_ / "sfm_without_rig";
  fs::create_directories(broken);
  fs::copy_file(place / "sfm" / "trajectory.txt", broken / "trajectory.txt");
  const std::string bad_args = "--set input=" + (root_ / "seq").string() +
                               " --set sfm=" + broken.string() +
                               " --set output=" + (root_ / "bad").string();
  EXPECT_NE(RunGraph("train_from_sfm.yaml", bad_args, root_ / "bad.log"), 0);
  const std::string log = FileText(root_ / "bad.log");
  EXPECT_NE(log.find((broken / "rig.yaml").string() + ": "), std::string::npos)
      << log;
}

TEST_F(PlaceDirectoryTest, MissingManifestIsNamed) {
  const fs::path place = Copy("no_manifest");
  fs::remove(place / "place.yaml");
  EXPECT_TRUE(Mentions(ValidatePlaceDirectory(place.string()), "place.yaml"));
}

TEST_F(PlaceDirectoryTest, MissingLabelMapBreaksTheCount) {
  const fs::path place = Copy("missing_label");
  fs::remove(place / "labels" / "cam1" / "000000.png");
  const auto problems = ValidatePlaceDirectory(place.string());
  EXPECT_TRUE(Mentions(problems, "label maps")) << Joined(problems);
}

TEST_F(PlaceDirectoryTest, UnknownInstanceIdIsNamed) {
  const fs::path place = Copy("unknown_id");
  const fs::path map = place / "labels" / "cam0" / "000000.png";
  cv::Mat ids = cv::imread(map.string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(ids.empty());
  ids.at<uint16_t>(0, 0) = 60000;
  ASSERT_TRUE(cv::imwrite(map.string(), ids));
  const auto problems = ValidatePlaceDirectory(place.string());
  EXPECT_TRUE(Mentions(problems, "labels/cam0/000000.png: id 60000"))
      << Joined(problems);
}

TEST_F(PlaceDirectoryTest, CorruptAnnotationAndMissingSfmFileAreNamed) {
  const fs::path place = Copy("corrupt");
  fs::path json;
  for (const auto& f : fs::recursive_directory_iterator(place / "annotations"))
    if (f.path().filename() != "coco.json" && f.is_regular_file()) {
      json = f.path();
      break;
    }
  ASSERT_FALSE(json.empty());
  std::ofstream(json) << "{\"shapes\": [";
  fs::remove(place / "sfm" / "cloud.ply");
  const auto problems = ValidatePlaceDirectory(place.string());
  EXPECT_TRUE(Mentions(
      problems, fs::relative(json, place).string() + ": bad LabelMe JSON"))
      << Joined(problems);
  EXPECT_TRUE(Mentions(problems, "sfm/cloud.ply: missing")) << Joined(problems);
}

// The place model train.yaml leaves is what `rir place info` reads back,
// and graphs/build_place_model.yaml rebuilds it from the place directory
// alone (plus the training frames) with the same files.
TEST_F(PlaceDirectoryTest, PlaceModelIsReadBackAndRebuiltWithoutSfm) {
  const fs::path place = root_ / "place";
  std::string info;
  ASSERT_EQ(RunPlace("info " + place.string(), &info), 0) << info;
  for (const char* line : {"keyframes:", "background:", "objects:", "cloud:"}) {
    EXPECT_NE(info.find(line), std::string::npos) << line << "\n" << info;
  }
  EXPECT_EQ(info.find("missing"), std::string::npos) << info;

  const fs::path again = Copy("rebuilt");
  for (const char* model : {"keyframes", "objects"}) fs::remove_all(again / model);
  for (const char* model : {"background.bt", "background_labels.bin", "cloud.ply"}) {
    fs::remove(again / model);
  }
  const std::string args = "--set input=" + (root_ / "seq").string() +
                           " --set place=" + again.string();
  // place.yaml records the training run's frames; another stride would pair
  // the label maps (named by the run's ticks) with other frames.
  const YAML::Node manifest = YAML::LoadFile((again / "place.yaml").string());
  ASSERT_TRUE(manifest["frames"]) << "place.yaml has no frames record";
  EXPECT_GT(manifest["frames"]["count"].as<int64_t>(), 1);
  ASSERT_NE(RunGraph("build_place_model.yaml", args + " --set stride=2",
                     root_ / "rebuild_stride.log"),
            0);
  const std::string stride_log = FileText(root_ / "rebuild_stride.log");
  EXPECT_NE(stride_log.find("place.yaml: the place's label maps are of"),
            std::string::npos)
      << stride_log;
  EXPECT_NE(stride_log.find("stride 2"), std::string::npos) << stride_log;
  ASSERT_TRUE(fs::exists(again / "place.yaml"));  // left as it was
  ASSERT_EQ(RunGraph("build_place_model.yaml", args, root_ / "rebuild.log"), 0)
      << FileText(root_ / "rebuild.log");
  EXPECT_TRUE(ValidatePlaceDirectory(again.string()).empty())
      << Joined(ValidatePlaceDirectory(again.string()));
  // The same model: train.yaml's in-memory SfM poses and trajectory.txt's
  // 9 decimals move a few points into neighbouring voxels, so the counts
  // agree within 1 % (the keyframes and objects exactly).
  const auto counts = [](const fs::path& dir) {
    std::map<std::string, int64_t> out;
    const YAML::Node m = YAML::LoadFile((dir / "place.yaml").string());
    for (const YAML::Node& e : m["entries"]) {
      if (e["count"]) out[e["name"].as<std::string>()] = e["count"].as<int64_t>();
    }
    return out;
  };
  const auto before = counts(place), after = counts(again);
  for (const char* name : {"keyframes", "objects"}) {
    EXPECT_EQ(after.at(name), before.at(name)) << name;
  }
  for (const char* name : {"background", "cloud"}) {
    EXPECT_GT(before.at(name), 0) << name;
    EXPECT_NEAR(after.at(name), before.at(name), 0.01 * before.at(name))
        << name;
  }
  std::string exported;
  EXPECT_EQ(RunPlace("export " + again.string() + " " +
                         (root_ / "export_ply").string(),
                     &exported),
            0)
      << exported;
  EXPECT_FALSE(fs::is_empty(root_ / "export_ply"));
}

// A place with a missing, corrupt or other-version file: `rir place info`
// fails naming the file.
TEST_F(PlaceDirectoryTest, PlaceInfoNamesMissingAndCorruptFiles) {
  const fs::path missing = Copy("info_missing");
  fs::remove(missing / "background.bt");
  std::string out;
  EXPECT_NE(RunPlace("info " + missing.string(), &out), 0);
  EXPECT_NE(out.find((missing / "background.bt").string()), std::string::npos)
      << out;

  const fs::path corrupt = Copy("info_corrupt");
  fs::resize_file(corrupt / "objects" / "clusters.bin",
                  fs::file_size(corrupt / "objects" / "clusters.bin") / 2);
  EXPECT_NE(RunPlace("info " + corrupt.string(), &out), 0);
  EXPECT_NE(out.find("clusters.bin"), std::string::npos) << out;

  const fs::path version = Copy("info_version");
  std::string manifest = FileText(version / "place.yaml");
  manifest.replace(manifest.find("format_version: 2"), 17, "format_version: 9");
  std::ofstream(version / "place.yaml") << manifest;
  EXPECT_NE(RunPlace("info " + version.string(), &out), 0);
  EXPECT_NE(out.find("format_version 9 is not supported"), std::string::npos)
      << out;
}

}  // namespace
}  // namespace rir::testing
