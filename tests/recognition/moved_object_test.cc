// A moved object, end to end at 640x480: the demo's room with a printed box
// that moves 29 cm and turns 30 degrees between training and test
// (tests/recognition/moved_box.yaml). The place is built from the
// simulator's ground truth (poses, labels) by graphs/build_place_model.yaml,
// so what is measured is the testing phase alone:
//  - the box is recognised with its motion (6D) within 1 cm and 2 degrees
//    of the simulator's (objects.yaml of both phases);
//  - its old place is not labelled as the box (the floor behind it is seen
//    now), and its new place is.

#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "engine/vision/io/image_io.h"
#include "tests/test_files.h"

namespace rir::testing {
namespace {

namespace fs = std::filesystem;

int Rir(const std::string& args, const fs::path& log) {
  return RunLogged(RIR_BINARY, args, log);
}

Eigen::Isometry3d ObjectPose(const fs::path& sequence,
                             const std::string& name) {
  const YAML::Node root = YAML::LoadFile((sequence / "objects.yaml").string());
  for (const YAML::Node& o : root["objects"]) {
    if (o["name"].as<std::string>() != name) continue;
    const auto t = o["t"].as<std::vector<double>>();
    const auto q = o["q_xyzw"].as<std::vector<double>>();
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() =
        Eigen::Quaterniond(q[3], q[0], q[1], q[2]).toRotationMatrix();
    pose.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    return pose;
  }
  ADD_FAILURE() << "no object " << name << " in " << sequence;
  return Eigen::Isometry3d::Identity();
}

Eigen::Isometry3d JsonPose(const nlohmann::json& p) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const auto& q = p["q_xyzw"];
  pose.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(p["t"][0], p["t"][1], p["t"][2]);
  return pose;
}

// A place directory from a simulated training sequence's ground truth.
void GroundTruthPlace(const fs::path& train, const fs::path& place) {
  fs::create_directories(place);
  fs::copy_file(train / "groundtruth.txt", place / "trajectory.txt");
  fs::copy_file(train / "rig_groundtruth.yaml", place / "calibrated_rig.yaml");
  fs::copy_file(train / "instances.yaml", place / "instances.yaml");
  fs::copy(train / "labels", place / "labels", fs::copy_options::recursive);
  std::ofstream(place / "place.yaml")
      << "format: rir.place\nformat_version: 1\n"
      << "made_by: the simulator's ground truth\n"
      << "sequence: " << fs::absolute(train).string() << "\nentries:\n"
      << "  - {name: rig, path: calibrated_rig.yaml, kind: file, what: true "
         "rig, made_by: simulator}\n"
      << "  - {name: trajectory, path: trajectory.txt, kind: file, what: true "
         "poses, made_by: simulator}\n"
      << "  - {name: labels, path: labels, kind: dir, what: true labels, "
         "made_by: simulator}\n"
      << "  - {name: instances, path: instances.yaml, kind: file, what: "
         "instances, made_by: simulator}\n";
}

TEST(MovedObject, IsRecognisedWithItsPoseAndItsOldPlaceIsNotIt) {
  const fs::path root = fs::temp_directory_path() /
                        ("rir_moved_object_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  const std::string place_file =
      std::string(RIR_SOURCE_DIR) + "/tests/recognition/moved_box.yaml";
  ASSERT_EQ(Rir("sim " + place_file + " --phase train --stride 2 --out " +
                    (root / "train").string(),
                root / "sim_train.log"),
            0)
      << FileText(root / "sim_train.log");
  ASSERT_EQ(Rir("sim " + place_file + " --phase test --stride 4 --out " +
                    (root / "test").string(),
                root / "sim_test.log"),
            0)
      << FileText(root / "sim_test.log");
  GroundTruthPlace(root / "train", root / "place");
  ASSERT_EQ(Rir("run " + std::string(RIR_SOURCE_DIR) +
                    "/graphs/build_place_model.yaml --no-cache --set input=" +
                    (root / "train").string() +
                    " --set place=" + (root / "place").string(),
                root / "model.log"),
            0)
      << FileText(root / "model.log");
  ASSERT_EQ(Rir("run " + std::string(RIR_SOURCE_DIR) +
                    "/graphs/test.yaml --no-cache --set place=" +
                    (root / "place").string() +
                    " --set input=" + (root / "test").string() +
                    " --set output=" + (root / "out").string(),
                root / "test.log"),
            0)
      << FileText(root / "test.log");

  // The box's instance id (the same in both phases and in the place).
  int32_t box = 0;
  for (const YAML::Node& i : YAML::LoadFile(
           (root / "place" / "instances.yaml").string())["instances"]) {
    if (i["category"].as<std::string>() == "box") box = i["id"].as<int32_t>();
  }
  ASSERT_GT(box, 0);

  // 1. Its motion, against the simulator's (the place's world is the
  // ground truth's: it was built from ground-truth poses).
  const Eigen::Isometry3d train_pose = ObjectPose(root / "train", "box");
  const Eigen::Isometry3d test_pose = ObjectPose(root / "test", "box");
  const Eigen::Isometry3d truth = test_pose * train_pose.inverse();
  ASSERT_GT(truth.translation().norm(), 0.2);  // it did move
  std::vector<double> err_m, err_deg;
  std::ifstream frames(root / "out" / "frames.jsonl");
  for (std::string line; std::getline(frames, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    for (const nlohmann::json& o : j["objects"]) {
      if (o["id"].get<int32_t>() != box) continue;
      const Eigen::Isometry3d est = JsonPose(o["now_from_training"]);
      // Where the motion takes the box's training origin, and the turn.
      err_m.push_back(
          (est * train_pose.translation() - test_pose.translation()).norm());
      err_deg.push_back(
          Eigen::AngleAxisd(est.linear().transpose() * truth.linear()).angle() *
          180.0 / M_PI);
    }
  }
  ASSERT_GE(err_m.size(), 3u)
      << "the box was recognised in " << err_m.size() << " frames";
  std::sort(err_m.begin(), err_m.end());
  std::sort(err_deg.begin(), err_deg.end());
  EXPECT_LE(err_m[err_m.size() / 2], 0.01);
  EXPECT_LE(err_deg[err_deg.size() / 2], 2.0);
  EXPECT_LE(err_m.back(), 0.02);

  // 2. Pixels labelled "box" are the box (its old place shows the floor
  // now), and most of the box is labelled.
  int64_t labelled_box = 0, right = 0, truth_box = 0;
  for (const auto& f :
       fs::recursive_directory_iterator(root / "out" / "labels")) {
    if (!f.is_regular_file()) continue;
    const fs::path rel = fs::relative(f.path(), root / "out" / "labels");
    StatusOr<cv::Mat> got = ReadLabelImage(f.path().string());
    StatusOr<cv::Mat> gt =
        ReadLabelImage((root / "test" / "labels" / rel).string());
    ASSERT_TRUE(got.ok() && gt.ok()) << rel;
    labelled_box += cv::countNonZero(*got == box);
    truth_box += cv::countNonZero(*gt == box);
    right += cv::countNonZero((*got == box) & (*gt == box));
  }
  ASSERT_GT(truth_box, 0);
  // What is left is floor at the box's foot, inside its 1 cm margin.
  EXPECT_GE(static_cast<double>(right) / labelled_box, 0.95)
      << labelled_box - right << " pixels labelled box that are not";
  EXPECT_GE(static_cast<double>(right) / truth_box, 0.8);
  if (std::getenv("RIR_KEEP_TEST_DIR") == nullptr) fs::remove_all(root);
}

}  // namespace
}  // namespace rir::testing
