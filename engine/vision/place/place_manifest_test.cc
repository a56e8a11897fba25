#include "engine/vision/place/place_manifest.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace rir {
namespace {

namespace fs = std::filesystem;

class ReadPlaceManifestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() /
            ("rir_read_place_" + std::to_string(::getpid())))
               .string();
    fs::remove_all(dir_);
    fs::create_directories(dir_ + "/labels");
    std::ofstream(dir_ + "/instances.yaml") << "instances: []\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  void WriteText(const std::string& text) {
    std::ofstream(dir_ + "/place.yaml") << text;
  }
  std::string Error() {
    StatusOr<PlaceManifestFile> m = ReadPlaceManifest(dir_);
    EXPECT_FALSE(m.ok());
    return m.ok() ? "" : m.status().ToString();
  }
  std::string dir_;
};

TEST_F(ReadPlaceManifestTest, RoundTripsWhatTheWriterWrites) {
  ASSERT_TRUE(WritePlaceManifest(
                  dir_, "test", "",
                  {{"labels", "labels", true, "maps", "node", 12},
                   {"instances", "instances.yaml", false, "table", "node", -1}})
                  .ok());
  StatusOr<PlaceManifestFile> m = ReadPlaceManifest(dir_);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->format_version, kPlaceFormatVersion);
  EXPECT_EQ(m->made_by, "test");
  ASSERT_EQ(m->entries.size(), 2u);
  EXPECT_TRUE(m->entries[0].is_dir);
  EXPECT_EQ(m->entries[0].count, 12);
  EXPECT_EQ(m->entries[1].count, -1);
  EXPECT_FALSE(m->frames.recorded());
  StatusOr<std::string> labels = m->Require("labels");
  ASSERT_TRUE(labels.ok());
  EXPECT_EQ(*labels, dir_ + "/labels");
  // An entry the place does not have, with the hint of who makes it.
  StatusOr<std::string> bg = m->Require("background", "graphs/build_place_model.yaml");
  ASSERT_FALSE(bg.ok());
  EXPECT_NE(bg.status().ToString().find("no entry 'background'"), std::string::npos);
  EXPECT_NE(bg.status().ToString().find("build_place_model"), std::string::npos);
  // A listed file that is gone is named.
  fs::remove(dir_ + "/instances.yaml");
  StatusOr<std::string> gone = m->Require("instances");
  ASSERT_FALSE(gone.ok());
  EXPECT_NE(gone.status().ToString().find("instances.yaml"), std::string::npos);
  EXPECT_NE(gone.status().ToString().find("missing"), std::string::npos);
}

TEST_F(ReadPlaceManifestTest, RoundTripsTheTrainingFrames) {
  ASSERT_TRUE(WritePlaceManifest(dir_, "test", "",
                                 {{"labels", "labels", true, "maps", "n", 3}},
                                 PlaceFrames{140, 2, 419})
                  .ok());
  StatusOr<PlaceManifestFile> m = ReadPlaceManifest(dir_);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_TRUE(m->frames.recorded());
  EXPECT_EQ(m->frames.count, 140);
  EXPECT_EQ(m->frames.first, 2);
  EXPECT_EQ(m->frames.last, 419);
  WriteText("format: rir.place\nformat_version: 2\nframes: {count: x}\n"
            "entries: []\n");
  EXPECT_NE(Error().find("place.yaml:3"), std::string::npos) << Error();
  EXPECT_NE(Error().find("'frames' must be {count, first, last}"),
            std::string::npos);
}

TEST_F(ReadPlaceManifestTest, BadManifestsNameTheFileAndWhatIsWrong) {
  EXPECT_NE(Error().find("place.yaml: missing"), std::string::npos);
  WriteText("format: rir.place\nformat_version: 3\nentries: []\n");
  EXPECT_NE(Error().find("format_version 3 is not supported"), std::string::npos);
  WriteText("format: other\nformat_version: 1\nentries: []\n");
  EXPECT_NE(Error().find("expected rir.place"), std::string::npos);
  WriteText("format: rir.place\nformat_version: 1\nentries:\n"
            "  - {name: a, path: x, kind: file}\n"
            "  - {name: a, path: y, kind: file}\n");
  EXPECT_NE(Error().find("place.yaml:5: entry 'a' listed twice"),
            std::string::npos);
  WriteText("format: rir.place\nformat_version: 1\nentries:\n"
            "  - {name: a, path: ../x, kind: file}\n");
  EXPECT_NE(Error().find("inside the place directory"), std::string::npos);
  WriteText("format: rir.place\nformat_version: 1\nentries:\n"
            "  - {name: a, path: x, kind: blob}\n");
  EXPECT_NE(Error().find("kind must be file or dir"), std::string::npos);
  WriteText("format: rir.place\nformat_version: [1\n");
  EXPECT_NE(Error().find("bad YAML"), std::string::npos);
}

}  // namespace
}  // namespace rir
