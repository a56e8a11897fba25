// graphs/train.yaml on small demo places, as a user runs it:
//  - SfM leaves frames unplaced (the demo at 320x240, every 3rd frame of the
//    scan, with the colour of its first three frames black, as with a
//    covered lens: no keypoints there): the run succeeds, the later stages
//    skip those frames and say so, the metric counts their pixels as missed;
//  - the demo at 160x120, where SfM places no frame at all: the run stops
//    saying so;
//  - a rerun into the same folder with another stride leaves exactly the
//    files place.yaml lists (checked by place_validator.h, which uses no
//    rir code, and against selection.yaml), and files rir did not make
//    stay.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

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

// `rir ARGS > LOG 2>&1`; the exit status.
int Rir(const std::string& args, const fs::path& log) {
  return RunLogged(RIR_ANNOT_BINARY, args, log);
}

int64_t FramesOf(const fs::path& seq) {
  int64_t frames = 0;
  std::ifstream in(seq / "frames.txt");
  for (std::string line; std::getline(in, line);) {
    frames += !line.empty() && line[0] != '#';
  }
  return frames;
}

// Files <camera>/NNNNNN.<ext> under `dir`, as "cam0/000012".
std::set<std::string> Numbered(const fs::path& dir, const std::string& ext) {
  std::set<std::string> out;
  for (const auto& f : fs::recursive_directory_iterator(dir)) {
    const std::string name = f.path().filename().string();
    if (f.is_regular_file() && f.path().extension() == ext &&
        name.size() == 6 + ext.size()) {
      out.insert(f.path().parent_path().filename().string() + "/" +
                 f.path().stem().string());
    }
  }
  return out;
}

// The images of selection.yaml, as "cam0/000012".
std::set<std::string> Selected(const fs::path& place) {
  std::set<std::string> out;
  std::istringstream in(FileText(place / "selection.yaml"));
  for (std::string line; std::getline(in, line);) {
    const size_t at = line.find("image: ");
    if (at != std::string::npos) out.insert(line.substr(at + 7, 11));
  }
  return out;
}

nlohmann::json Json(const fs::path& path) {
  return nlohmann::json::parse(FileText(path));
}

class TrainRerunTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() /
            ("rir_train_rerun_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  // `rir sim demo --phase train` at `resolution` with `options` into
  // root_/NAME, once.
  static fs::path Demo(const std::string& name, const std::string& resolution,
                       const std::string& options) {
    const fs::path seq = root_ / name;
    if (!fs::exists(seq / "frames.txt")) {
      const int code = Rir("sim demo --phase train --resolution " + resolution +
                               " " + options + " --out " + seq.string(),
                           root_ / (name + ".log"));
      EXPECT_EQ(code, 0) << FileText(root_ / (name + ".log"));
    }
    return seq;
  }
  // The 320x240 demo, every 3rd frame, colour of frames 0..2 black.
  static fs::path CoveredStart() {
    const bool made = fs::exists(root_ / "covered" / "frames.txt");
    const fs::path seq = Demo("covered", "320x240", "--stride 3");
    for (int cam = 0; !made && cam < 4; ++cam) {
      for (int frame = 0; frame < 3; ++frame) {
        char name[32];
        std::snprintf(name, sizeof(name), "cam%d/color/%06d.png", cam, frame);
        cv::Mat color = cv::imread((seq / name).string(), cv::IMREAD_COLOR);
        EXPECT_FALSE(color.empty()) << name;
        color.setTo(cv::Scalar::all(0));
        EXPECT_TRUE(cv::imwrite((seq / name).string(), color)) << name;
      }
    }
    return seq;
  }
  // graphs/train.yaml on `seq` into `place` at `stride`; the exit status,
  // the log in `log`.
  static int Train(const fs::path& seq, const fs::path& place, int stride,
                   std::string* log) {
    const fs::path log_path = root_ / ("run_" + place.filename().string() +
                                       "_" + std::to_string(stride) + ".log");
    const int code =
        Rir("run " + std::string(RIR_SOURCE_DIR) +
                "/graphs/train.yaml --threads 2 --set input=" + seq.string() +
                " --set output=" + place.string() +
                " --set stride=" + std::to_string(stride),
            log_path);
    *log = FileText(log_path);
    return code;
  }
  // The place is complete, its folders hold what place.yaml lists, and the
  // unplaced frames of the metric are the frames without a label map.
  static void ExpectConsistentPlace(const fs::path& seq, const fs::path& place,
                                    int stride) {
    const std::vector<std::string> problems = ValidatePlaceDirectory(
        place.string(),
        {{"rig", "trajectory", "selection", "annotations", "instances",
          "labels", "local_to_global", "sfm", "top_view"}});
    EXPECT_TRUE(problems.empty()) << Joined(problems);
    // One LabelMe file per selected view, none of another run.
    EXPECT_EQ(Numbered(place / "annotations", ".json"), Selected(place));
    const nlohmann::json metrics = Json(place / "label_metrics.json");
    const int64_t frames = (FramesOf(seq) + stride - 1) / stride;
    const int64_t unplaced = metrics["unplaced"]["frames"].get<int64_t>();
    const std::set<std::string> maps = Numbered(place / "labels", ".png");
    EXPECT_EQ(static_cast<int64_t>(maps.size()), 4 * (frames - unplaced));
    for (const auto& tick : metrics["unplaced"]["ticks"]) {
      char name[16];
      std::snprintf(name, sizeof(name), "cam0/%06d", tick.get<int>());
      EXPECT_FALSE(maps.count(name)) << name;
    }
  }

  static fs::path root_;
};

fs::path TrainRerunTest::root_;

// SfM cannot place the frames without keypoints, frame 0 among them: the
// run succeeds without them and every stage says how many it skipped.
TEST_F(TrainRerunTest, UnplacedFramesAreSkipped) {
  const fs::path seq = CoveredStart();
  const fs::path place = root_ / "place_covered";
  std::string log;
  ASSERT_EQ(Train(seq, place, 1, &log), 0) << log;
  const nlohmann::json sfm = Json(place / "sfm" / "report.json");
  ASSERT_FALSE(sfm["flagged_frames"].empty()) << "SfM placed every frame";
  EXPECT_EQ(sfm["flagged_frames"][0]["frame"], 0);
  for (const char* line :
       {"select: skipped ", "associate: skipped ", "propagate: skipped "}) {
    EXPECT_NE(log.find(line), std::string::npos) << line << "\n" << log;
  }
  EXPECT_NE(log.find("unplaced frames"), std::string::npos) << log;
  EXPECT_NE(log.find("scored as unlabelled"), std::string::npos) << log;
  const nlohmann::json metrics = Json(place / "label_metrics.json");
  EXPECT_GE(metrics["unplaced"]["frames"].get<int64_t>(), 1);
  EXPECT_EQ(metrics["unplaced"]["ticks"][0], 0);
  EXPECT_EQ(metrics["unplaced"]["treatment"], "scored as unlabelled");
  EXPECT_GT(metrics["unplaced"]["truth_px"].get<int64_t>(), 0);
  ExpectConsistentPlace(seq, place, 1);
}

// The same folder again at stride 2: the first run's annotations and maps
// of frames the second did not label are gone, files of other names are
// not.
TEST_F(TrainRerunTest, RerunWithAnotherStrideLeavesOnlyItsFiles) {
  const fs::path seq = CoveredStart();
  const fs::path place = root_ / "place_rerun";
  std::string log;
  ASSERT_EQ(Train(seq, place, 1, &log), 0) << log;
  const std::set<std::string> first = Numbered(place / "annotations", ".json");
  const std::vector<fs::path> foreign = {
      place / "notes.txt", place / "annotations" / "cam0" / "notes.json",
      place / "annotations" / "README.md", place / "labels" / "cam0" / "a.png",
      place / "labels" / "cam0" / "12.png"};
  for (const fs::path& f : foreign) std::ofstream(f) << "mine\n";
  ASSERT_EQ(Train(seq, place, 2, &log), 0) << log;
  for (const fs::path& f : foreign) {
    EXPECT_TRUE(fs::exists(f)) << f << " was removed";
    fs::remove(f);  // the validator names files that are not rir's
  }
  ExpectConsistentPlace(seq, place, 2);
  // The second run did change the annotated views.
  EXPECT_NE(Numbered(place / "annotations", ".json"), first);
}

// At 160x120 the demo's images have too few keypoints and SfM places no
// frame: the run stops naming that, not a tick.
TEST_F(TrainRerunTest, NoPlacedFrameStopsTheRunSayingSo) {
  const fs::path seq = Demo("demo_160x120", "160x120", "");
  std::string log;
  EXPECT_NE(Train(seq, root_ / "place160", 1, &log), 0);
  EXPECT_NE(log.find("TRAJECTORY: none of the " +
                     std::to_string(FramesOf(seq)) + " frames has a pose"),
            std::string::npos)
      << log;
}

}  // namespace
}  // namespace rir::testing
