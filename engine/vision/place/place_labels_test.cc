#include "engine/vision/place/place_labels.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"

namespace rir {
namespace {

namespace fs = std::filesystem;

class PlaceLabelsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rir_place_labels_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "labels" / "cam1");
    InstanceTable table;
    table.instances[3] = InstanceInfo{3, "mug", true, {1, 2, 3}, ""};
    ASSERT_TRUE(WriteInstanceTable(table, (dir_ / "instances.yaml").string())
                    .ok());
    cv::Mat ids(4, 5, CV_32SC1, cv::Scalar(0));
    ids.at<int32_t>(2, 3) = 3;
    ASSERT_TRUE(
        WriteLabelImage((dir_ / "labels/cam1/000007.png").string(), ids).ok());
    // Not of the layout: ignored.
    ASSERT_TRUE(
        WriteLabelImage((dir_ / "labels/cam1/12.png").string(), ids).ok());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(PlaceLabelsTest, ListsLayoutFilesAndReadsIds) {
  StatusOr<PlaceLabels> labels =
      PlaceLabels::Open((dir_ / "labels").string(),
                        (dir_ / "instances.yaml").string(), {"cam0", "cam1"});
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  ASSERT_EQ(labels->keys().size(), 1u);
  EXPECT_EQ(labels->keys()[0].tick, 7);
  EXPECT_EQ(labels->keys()[0].camera, 1);
  StatusOr<cv::Mat> ids = labels->Read(ImageKey{7, 1});
  ASSERT_TRUE(ids.ok()) << ids.status().ToString();
  EXPECT_EQ(ids->type(), CV_32SC1);
  EXPECT_EQ(ids->at<int32_t>(2, 3), 3);
  ASSERT_NE(labels->Find(3), nullptr);
  EXPECT_EQ(labels->Find(3)->category, "mug");
  EXPECT_EQ(labels->Find(4), nullptr);
  EXPECT_FALSE(labels->Read(ImageKey{7, 0}).ok());
}

TEST_F(PlaceLabelsTest, ArtifactsNeedBothKinds) {
  ArtifactList files;
  files.items.push_back({"labels", (dir_ / "labels").string(), true, "", "", 1});
  StatusOr<PlaceLabels> labels =
      PlaceLabels::FromArtifacts(files, {"cam0", "cam1"}, "LABELS");
  ASSERT_FALSE(labels.ok());
  EXPECT_NE(labels.status().ToString().find("instances"), std::string::npos);
  files.items.push_back(
      {"instances", (dir_ / "instances.yaml").string(), false, "", "", -1});
  EXPECT_TRUE(PlaceLabels::FromArtifacts(files, {"cam0", "cam1"}, "LABELS").ok());
}

TEST_F(PlaceLabelsTest, NoMapsIsAnErrorNamingTheFolder) {
  StatusOr<PlaceLabels> labels = PlaceLabels::Open(
      (dir_ / "labels").string(), (dir_ / "instances.yaml").string(), {"cam0"});
  ASSERT_FALSE(labels.ok());
  EXPECT_NE(labels.status().ToString().find("labels"), std::string::npos);
}

}  // namespace
}  // namespace rir
