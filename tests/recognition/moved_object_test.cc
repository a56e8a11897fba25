// A moved object, end to end at 640x480: the demo's room with a printed box
// that moves 29 cm and turns 30 degrees between training and test
// (tests/recognition/moved_box.yaml). The place is built from the
// simulator's ground truth (poses, labels) by graphs/build_place_model.yaml,
// so what is measured is the testing phase alone:
//  - the box is recognised with its motion (6D) within 1 cm and 2 degrees
//    of the simulator's (objects.yaml of both phases);
//  - its old place is not labelled as the box (the floor behind it is seen
//    now), and its new place is;
//  - when recognition misses it (a run without object recognition), the
//    requests cover it; the answer "box" folded into the place (rir place
//    fold) is the known box again, not a new instance, its model moves to
//    where it stands now (within 1 cm and 2 degrees), and a later run
//    labels it there.

#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "engine/vision/io/image_io.h"
#include "engine/vision/place/object_library.h"
#include "tests/recognition/answer_requests.h"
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

// Pixels labelled `box` in a run's label maps, of them those the test
// sequence's ground truth labels `box`, and the truth's own count.
struct BoxPixels {
  int64_t labelled = 0, right = 0, truth = 0;
};
BoxPixels CountBoxPixels(const fs::path& run, const fs::path& test,
                         int32_t box) {
  BoxPixels px;
  for (const auto& f : fs::recursive_directory_iterator(run / "labels")) {
    if (!f.is_regular_file()) continue;
    const fs::path rel = fs::relative(f.path(), run / "labels");
    StatusOr<cv::Mat> got = ReadLabelImage(f.path().string());
    StatusOr<cv::Mat> gt = ReadLabelImage((test / "labels" / rel).string());
    EXPECT_TRUE(got.ok() && gt.ok()) << rel;
    if (!got.ok() || !gt.ok()) continue;
    px.labelled += cv::countNonZero(*got == box);
    px.truth += cv::countNonZero(*gt == box);
    px.right += cv::countNonZero((*got == box) & (*gt == box));
  }
  return px;
}

class MovedObjectTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() /
            ("rir_moved_object_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    const std::string place_file =
        std::string(RIR_SOURCE_DIR) + "/tests/recognition/moved_box.yaml";
    ASSERT_EQ(Rir("sim " + place_file + " --phase train --stride 2 --out " +
                      (root_ / "train").string(),
                  root_ / "sim_train.log"),
              0)
        << FileText(root_ / "sim_train.log");
    ASSERT_EQ(Rir("sim " + place_file + " --phase test --stride 4 --out " +
                      (root_ / "test").string(),
                  root_ / "sim_test.log"),
              0)
        << FileText(root_ / "sim_test.log");
    GroundTruthPlace(root_ / "train", root_ / "place");
    ASSERT_EQ(Rir("run " + std::string(RIR_SOURCE_DIR) +
                      "/graphs/build_place_model.yaml --no-cache --set input=" +
                      (root_ / "train").string() +
                      " --set place=" + (root_ / "place").string(),
                  root_ / "model.log"),
              0)
        << FileText(root_ / "model.log");
    // The box's instance id (the same in both phases and in the place).
    for (const YAML::Node& i : YAML::LoadFile(
             (root_ / "place" / "instances.yaml").string())["instances"]) {
      if (i["category"].as<std::string>() == "box") {
        box_ = i["id"].as<int32_t>();
      }
    }
  }
  static void TearDownTestSuite() {
    if (std::getenv("RIR_KEEP_TEST_DIR") == nullptr) fs::remove_all(root_);
  }
  // graphs/test.yaml on `place` into root_/out; the exit status.
  static int Test(const std::string& place, const std::string& out,
                  const std::string& extra = "") {
    return Rir("run " + std::string(RIR_SOURCE_DIR) +
                   "/graphs/test.yaml --no-cache --set place=" +
                   (root_ / place).string() +
                   " --set input=" + (root_ / "test").string() +
                   " --set output=" + (root_ / out).string() + " " + extra,
               root_ / (out + ".log"));
  }

  static fs::path root_;
  static int32_t box_;
};
fs::path MovedObjectTest::root_;
int32_t MovedObjectTest::box_ = 0;

TEST_F(MovedObjectTest, IsRecognisedWithItsPoseAndItsOldPlaceIsNotIt) {
  const fs::path root = root_;
  ASSERT_EQ(Test("place", "out"), 0) << FileText(root / "out.log");
  const int32_t box = box_;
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
  const BoxPixels px = CountBoxPixels(root / "out", root / "test", box);
  const int64_t labelled_box = px.labelled, right = px.right,
                truth_box = px.truth;
  ASSERT_GT(truth_box, 0);
  // What is left is floor at the box's foot, inside its 1 cm margin.
  EXPECT_GE(static_cast<double>(right) / labelled_box, 0.95)
      << labelled_box - right << " pixels labelled box that are not";
  EXPECT_GE(static_cast<double>(right) / truth_box, 0.8);
}

TEST_F(MovedObjectTest, AnAnsweredMovedObjectMovesItsModel) {
  ASSERT_GT(box_, 0);
  fs::copy(root_ / "place", root_ / "place_fold", fs::copy_options::recursive);
  ASSERT_EQ(Test("place_fold", "missed", "--set label.recognize_objects=false"),
            0)
      << FileText(root_ / "missed.log");
  const BoxPixels missed =
      CountBoxPixels(root_ / "missed", root_ / "test", box_);
  const std::set<int32_t> answered = AnswerRequestsFromTruth(
      root_ / "missed", root_ / "test",
      [&](const InstanceInfo& i) { return i.id == box_; });
  ASSERT_EQ(answered.count(box_), 1u) << "no request covers the moved box";
  const fs::path log = root_ / "fold.log";
  ASSERT_EQ(Rir("place fold " + (root_ / "place_fold").string() + " --run " +
                    (root_ / "missed").string(),
                log),
            0)
      << FileText(log);
  const std::string text = FileText(log);
  EXPECT_NE(text.find(" 0 new instances"), std::string::npos) << text;
  EXPECT_NE(text.find("1 object models moved (ids " + std::to_string(box_)),
            std::string::npos)
      << text;

  // The model's box against the simulator's motion.
  StatusOr<ObjectLibrary> before =
      LoadObjectLibrary((root_ / "place" / "objects").string());
  StatusOr<ObjectLibrary> after =
      LoadObjectLibrary((root_ / "place_fold" / "objects").string());
  ASSERT_TRUE(before.ok() && after.ok());
  const ObjectModel* old_model = before->Find(box_);
  const ObjectModel* new_model = after->Find(box_);
  ASSERT_TRUE(old_model != nullptr && new_model != nullptr);
  const Eigen::Isometry3d truth = ObjectPose(root_ / "test", "box") *
                                  ObjectPose(root_ / "train", "box").inverse();
  const Rigid3d& old_box = old_model->box.world_from_object;
  const Rigid3d& new_box = new_model->box.world_from_object;
  const Eigen::Vector3d expected = truth * old_box.translation;
  EXPECT_LT((new_box.translation - expected).norm(), 0.01)
      << "box now at " << new_box.translation.transpose() << ", truth "
      << expected.transpose();
  const Eigen::Matrix3d turn = new_box.rotation.toRotationMatrix() *
                               old_box.rotation.toRotationMatrix().transpose();
  EXPECT_LT(Eigen::AngleAxisd(turn.transpose() * truth.linear()).angle() *
                180.0 / M_PI,
            2.0);

  // A later run labels the box where it stands now: by the answered views,
  // which joined the keyframes, and, where recognition finds it, as an
  // object that did not move since the fold.
  ASSERT_EQ(Test("place_fold", "after"), 0) << FileText(root_ / "after.log");
  const BoxPixels later = CountBoxPixels(root_ / "after", root_ / "test", box_);
  ASSERT_GT(later.truth, 0);
  std::printf(
      "box recall / precision: %.3f / %.3f without recognition, %.3f / %.3f "
      "after the fold\n",
      static_cast<double>(missed.right) / missed.truth,
      static_cast<double>(missed.right) / std::max<int64_t>(1, missed.labelled),
      static_cast<double>(later.right) / later.truth,
      static_cast<double>(later.right) / std::max<int64_t>(1, later.labelled));
  EXPECT_GE(static_cast<double>(later.right) / later.truth, 0.8);
  EXPECT_GE(static_cast<double>(later.right) / later.labelled, 0.95);
  std::ifstream frames(root_ / "after" / "frames.jsonl");
  for (std::string line; std::getline(frames, line);) {
    for (const nlohmann::json& o : nlohmann::json::parse(line)["objects"]) {
      if (o["id"].get<int32_t>() == box_) {
        EXPECT_LT(o["moved_m"].get<double>(), 0.02);
      }
    }
  }
}

}  // namespace
}  // namespace rir::testing
