// `rir annotate export`: the bundle written from a synthetic rig sequence
// and from the real 7-Scenes frames, view selection sources, bad inputs.

#include "tools/annotate_bundle.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>

#include "engine/vision/io/image_io.h"
#include "engine/vision/io/labelme.h"
#include "tests/annotator/annotator_test_data.h"

namespace rir::annotate {
namespace {

namespace fs = std::filesystem;

class BundleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("rir_bundle_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    seq_ = (root_ / "seq").string();
    ASSERT_TRUE(testing::WriteSyntheticSequence(seq_).ok());
  }
  void TearDown() override { fs::remove_all(root_); }
  void WriteFile(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
  }
  fs::path root_;
  std::string seq_;
};

TEST_F(BundleTest, StrideExportWritesImagesManifestAndEmptyLabelMe) {
  ExportOptions opt;
  opt.place = seq_;
  opt.out = (root_ / "bundle").string();
  opt.stride = 2;
  StatusOr<Bundle> b = ExportBundle(opt);
  ASSERT_TRUE(b.ok()) << b.status();
  // Ticks 0 and 2, both cameras.
  ASSERT_EQ(b->tasks.size(), 4u);
  EXPECT_EQ(b->tasks[0].id, "cam0_000000");
  EXPECT_EQ(b->tasks[1].id, "cam1_000000");
  EXPECT_EQ(b->tasks[3].id, "cam1_000002");
  EXPECT_EQ(b->selection, "--stride 2");
  EXPECT_EQ(b->source_format, "rig_sequence");
  EXPECT_EQ(b->categories, (std::vector<std::string>{"box", "mug", "table"}));
  for (const Task& t : b->tasks) {
    StatusOr<cv::Mat> img = ReadColorImage(b->dir + "/" + t.image);
    ASSERT_TRUE(img.ok()) << img.status();
    const cv::Mat expected = testing::SyntheticColor(
        t.camera == "cam0" ? 0 : 1, static_cast<int>(t.tick), 320, 240);
    EXPECT_EQ(cv::norm(*img, expected, cv::NORM_INF), 0) << t.id;
    LabelMeExpectation expect{t.id + ".png", 320, 240};
    StatusOr<LabelMeDocument> doc =
        ReadLabelMe(b->dir + "/" + t.annotation, expect);
    ASSERT_TRUE(doc.ok()) << doc.status();
    EXPECT_TRUE(doc->shapes.empty());
  }
  std::ifstream cats(b->dir + "/categories.txt");
  std::string all((std::istreambuf_iterator<char>(cats)), {});
  EXPECT_EQ(all, "box\nmug\ntable\n");
  // Read back from disk equals what export returned.
  StatusOr<Bundle> again = ReadBundle(opt.out);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->tasks.size(), 4u);
}

TEST_F(BundleTest, SelectedViewsFileWinsOverDefaultAndKeepsPickOrder) {
  WriteFile(seq_ + "/selected_views.txt",
            "# picked by view selection\ncam1 3\ncam0:1\ncam1/000000\n");
  ExportOptions opt;
  opt.place = seq_;
  StatusOr<Bundle> b = ExportBundle(opt);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->selection, "selected_views.txt");
  ASSERT_EQ(b->tasks.size(), 3u);
  EXPECT_EQ(b->tasks[0].id, "cam1_000003");
  EXPECT_EQ(b->tasks[1].id, "cam0_000001");
  EXPECT_EQ(b->tasks[2].id, "cam1_000000");
  EXPECT_TRUE(fs::exists(seq_ + "/annotation_bundle/tasks.json"));
  // A second export refuses to replace the bundle without --overwrite.
  StatusOr<Bundle> twice = ExportBundle(opt);
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.status().message().find("--overwrite"), std::string::npos);
}

TEST_F(BundleTest, SelectionYamlOfTheAnnotationPlugin) {
  // As annotation/WriteResults writes it (image name, camera index).
  WriteFile(
      seq_ + "/selection.yaml",
      "total_surface_voxels: 120\nimages:\n"
      "  - {image: cam1/000002, tick: 2, camera: 1, covered_after: 80}\n"
      "  - {image: cam0/000003, tick: 3, camera: 0, covered_after: 120}\n");
  ExportOptions opt;
  opt.place = seq_;
  opt.out = (root_ / "b").string();
  StatusOr<Bundle> b = ExportBundle(opt);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->selection, "selection.yaml");
  ASSERT_EQ(b->tasks.size(), 2u);
  EXPECT_EQ(b->tasks[0].id, "cam1_000002");
  EXPECT_EQ(b->tasks[1].id, "cam0_000003");
  // Camera by rig index, without an image name.
  StatusOr<std::vector<View>> v =
      ParseSelectedViews("images:\n  - {tick: 1, camera: 1}\n", "sel.yaml");
  ASSERT_TRUE(v.ok()) << v.status();
  WriteFile(seq_ + "/selection.yaml", "images:\n  - {tick: 1, camera: 1}\n");
  opt.overwrite = true;
  b = ExportBundle(opt);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->tasks.back().id, "cam1_000001");
}

TEST_F(BundleTest, OverwriteKeepsExistingAnnotations) {
  ExportOptions opt;
  opt.place = seq_;
  opt.out = (root_ / "b").string();
  opt.frames = "cam0:0";
  ASSERT_TRUE(ExportBundle(opt).ok());
  const std::string json = opt.out + "/tasks/cam0_000000.json";
  WriteFile(json, "{\"human\": \"work\"}");
  opt.overwrite = true;
  ASSERT_TRUE(ExportBundle(opt).ok());
  std::ifstream in(json);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text, "{\"human\": \"work\"}");
}

TEST_F(BundleTest, YamlSelectionAndFramesOption) {
  StatusOr<std::vector<View>> v = ParseSelectedViews(
      "views:\n  - {camera: cam0, tick: 2}\n  - {camera: cam1, tick: 0}\n",
      "sel.yaml");
  ASSERT_TRUE(v.ok()) << v.status();
  ASSERT_EQ(v->size(), 2u);
  EXPECT_EQ((*v)[0].camera, "cam0");
  EXPECT_EQ((*v)[0].tick, 2);
  StatusOr<std::vector<View>> f = ParseFramesOption("cam0:12, cam1:40");
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ((*f)[1].tick, 40);
}

TEST_F(BundleTest, BadSelectionsNameFileLineAndView) {
  StatusOr<std::vector<View>> bad =
      ParseSelectedViews("cam0 1\ncam0 one\n", "/p/selected_views.txt");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("/p/selected_views.txt:2"),
            std::string::npos)
      << bad.status();
  EXPECT_FALSE(ParseFramesOption("cam0-3").ok());
  EXPECT_FALSE(ParseSelectedViews("# nothing\n", "x").ok());

  ExportOptions opt;
  opt.place = seq_;
  opt.out = (root_ / "b").string();
  opt.frames = "cam0:9";
  StatusOr<Bundle> range = ExportBundle(opt);
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.status().message().find("tick outside [0, 3]"),
            std::string::npos)
      << range.status();
  opt.frames = "cam7:1";
  StatusOr<Bundle> cam = ExportBundle(opt);
  ASSERT_FALSE(cam.ok());
  EXPECT_NE(cam.status().message().find("no camera 'cam7'"), std::string::npos);
  EXPECT_FALSE(fs::exists(opt.out + "/tasks.json"));

  opt.place = (root_ / "missing").string();
  EXPECT_EQ(ExportBundle(opt).status().code(), StatusCode::kNotFound);
}

TEST_F(BundleTest, PlaceDirectoryWithPlaceYamlAndCategoriesFile) {
  const fs::path place = root_ / "place";
  fs::create_directories(place);
  WriteFile((place / "place.yaml").string(), "sequence: ../seq\n");
  WriteFile((place / "categories.txt").string(), "chair\n# comment\nmug\n");
  WriteFile((place / "selected_views.txt").string(), "cam0 0\n");
  ExportOptions opt;
  opt.place = place.string();
  StatusOr<Bundle> b = ExportBundle(opt);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->categories, (std::vector<std::string>{"chair", "mug"}));
  EXPECT_EQ(b->tasks.size(), 1u);
  EXPECT_TRUE(fs::exists(place / "annotation_bundle/tasks/cam0_000000.png"));
}

TEST_F(BundleTest, ManifestWithTraversalIsRefused) {
  const fs::path dir = root_ / "evil";
  fs::create_directories(dir);
  WriteFile((dir / "tasks.json").string(),
            R"({"format": "rir.annotation_bundle", "version": 1, "tasks": [
              {"id": "a", "width": 4, "height": 4, "image": "a.png",
               "annotation": "../../etc/passwd"}]})");
  StatusOr<Bundle> b = ReadBundle(dir.string());
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("tasks[0]"), std::string::npos);
}

TEST(RealData, SevenScenesFramesBecomeTasks) {
  const char* data = std::getenv("RIR_DATA_DIR");
  const std::string dir =
      data ? std::string(data) + "/7scenes-redkitchen-a" : std::string();
  if (dir.empty() || !fs::is_directory(dir)) {
    GTEST_SKIP() << "real data not found (RIR_DATA_DIR=" << (data ? data : "")
                 << ")";
  }
  const fs::path out = fs::temp_directory_path() /
                       ("rir_bundle_7scenes_" + std::to_string(::getpid()));
  fs::remove_all(out);
  ExportOptions opt;
  opt.place = dir;
  opt.out = out.string();
  opt.stride = 20;
  StatusOr<Bundle> b = ExportBundle(opt);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->source_format, "frame_folder");
  ASSERT_EQ(b->tasks.size(), 3u);  // frames 0, 20, 40 of 50
  for (const Task& t : b->tasks) {
    EXPECT_EQ(t.width, 640);
    EXPECT_EQ(t.height, 480);
    StatusOr<cv::Mat> img = ReadColorImage(b->dir + "/" + t.image, {640, 480});
    ASSERT_TRUE(img.ok()) << img.status();
    EXPECT_GT(cv::norm(*img, cv::NORM_L1), 0);
  }
  fs::remove_all(out);
}

}  // namespace
}  // namespace rir::annotate
