// A rig sequence folder appears whole or not at all: the writer fills a
// marked partial folder beside it and moves it into place in Finish; the
// reader refuses a marked folder and one whose frames.txt lists frames
// without files.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/io_test_util.h"
#include "engine/vision/io/rig_sequence_writer.h"

namespace rir {
namespace {
namespace fs = std::filesystem;
using testing::Contains;
using testing::TempDir;

Rig OneCameraTestRig() {
  Camera c;
  c.name = "cam0";
  c.width = 16;
  c.height = 12;
  c.fx = c.fy = 20;
  c.cx = 7.5;
  c.cy = 5.5;
  Rig rig;
  rig.cameras.push_back(c);
  return rig;
}

RigFrame Frame(int k) {
  RigFrame f;
  f.tick = k;
  f.timestamp_s = 0.1 * k;
  RgbdImage image;
  image.color = cv::Mat(12, 16, CV_8UC3, cv::Scalar(k, 2, 3));
  image.depth = cv::Mat(12, 16, CV_32FC1, cv::Scalar(1.0 + k));
  f.images.push_back(image);
  return f;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Entries of `dir` (names), to see what a writer left.
std::vector<std::string> Names(const std::string& dir) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(RigSequenceAtomic, NothingAppearsBeforeFinishAndNothingStaysWithout) {
  TempDir dir;
  {
    auto writer = RigSequenceWriter::Create(dir / "seq", OneCameraTestRig());
    ASSERT_TRUE(writer.ok()) << writer.status();
    for (int k = 0; k < 3; ++k) ASSERT_TRUE((*writer)->Write(Frame(k)).ok());
    EXPECT_FALSE(fs::exists(dir / "seq"));
    // The partial folder is marked, and the reader refuses it.
    const std::string partial = (*writer)->write_path();
    EXPECT_TRUE(Contains(partial, dir / "seq.partial-")) << partial;
    EXPECT_TRUE(fs::exists(partial + "/" + kUnfinishedMarker));
    auto reader = OpenDataset(partial, {});
    ASSERT_FALSE(reader.ok());
    EXPECT_TRUE(Contains(reader.status().ToString(), "unfinished rig sequence"))
        << reader.status();
    // Destroyed without Finish: the writer removes it.
  }
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{});
  {
    auto writer = RigSequenceWriter::Create(dir / "seq", OneCameraTestRig());
    ASSERT_TRUE(writer.ok()) << writer.status();
    for (int k = 0; k < 3; ++k) ASSERT_TRUE((*writer)->Write(Frame(k)).ok());
    ASSERT_TRUE((*writer)->Finish().ok());
    ASSERT_TRUE((*writer)->Finish().ok());  // idempotent
    EXPECT_EQ((*writer)->write_path(), (*writer)->path());
  }
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"seq"});
  EXPECT_FALSE(fs::exists(dir / ("seq/" + std::string(kUnfinishedMarker))));
  auto reader = OpenDataset(dir / "seq", {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->num_frames(), 3);
}

TEST(RigSequenceAtomic, OverwriteReplacesOnlyAfterFinish) {
  TempDir dir;
  auto write = [&](int frames, bool finish) {
    RigSequenceWriterOptions options;
    options.overwrite = true;
    auto writer = RigSequenceWriter::Create(dir / "seq", OneCameraTestRig(),
                                            std::nullopt, options);
    ASSERT_TRUE(writer.ok()) << writer.status();
    for (int k = 0; k < frames; ++k) {
      ASSERT_TRUE((*writer)->Write(Frame(k)).ok());
    }
    if (finish) ASSERT_TRUE((*writer)->Finish().ok());
  };
  write(4, true);
  write(2, false);  // abandoned: the old one stays
  EXPECT_EQ(OpenDataset(dir / "seq", {}).value()->num_frames(), 4);
  write(2, true);
  EXPECT_EQ(OpenDataset(dir / "seq", {}).value()->num_frames(), 2);
  EXPECT_FALSE(fs::exists(dir / "seq/cam0/color/000003.png"));
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"seq"});
  // Without overwrite the sequence is refused, and a folder holding other
  // files is refused either way.
  EXPECT_EQ(RigSequenceWriter::Create(dir / "seq", OneCameraTestRig())
                .status()
                .code(),
            StatusCode::kAlreadyExists);
  testing::WriteText(dir / "other/notes.txt", "mine\n");
  RigSequenceWriterOptions overwrite;
  overwrite.overwrite = true;
  auto other = RigSequenceWriter::Create(dir / "other", OneCameraTestRig(),
                                         std::nullopt, overwrite);
  ASSERT_FALSE(other.ok());
  EXPECT_TRUE(Contains(other.status().ToString(), "no rig sequence"))
      << other.status();
  // An empty folder is fine (and a trailing slash names the same folder).
  fs::create_directories(dir / "empty");
  auto empty = RigSequenceWriter::Create(dir / "empty/", OneCameraTestRig());
  ASSERT_TRUE(empty.ok()) << empty.status();
  ASSERT_TRUE((*empty)->Write(Frame(0)).ok());
  ASSERT_TRUE((*empty)->Finish().ok());
  EXPECT_EQ(OpenDataset(dir / "empty", {}).value()->num_frames(), 1);
}

TEST(RigSequenceAtomic, ReaderRefusesListedFramesWithoutFiles) {
  TempDir dir;
  {
    auto writer = RigSequenceWriter::Create(dir / "seq", OneCameraTestRig());
    ASSERT_TRUE(writer.ok()) << writer.status();
    for (int k = 0; k < 3; ++k) ASSERT_TRUE((*writer)->Write(Frame(k)).ok());
    ASSERT_TRUE((*writer)->Finish().ok());
  }
  // frames.txt lists a fourth frame that has no images.
  testing::WriteText(dir / "seq/frames.txt",
                     "# tick timestamp_s\n0 0.0\n1 0.1\n2 0.2\n3 0.3\n");
  auto reader = OpenDataset(dir / "seq", {});
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), StatusCode::kDataLoss);
  EXPECT_TRUE(Contains(reader.status().ToString(),
                       dir / "seq/cam0/color/000003.png: no such file"))
      << reader.status();
  EXPECT_TRUE(Contains(reader.status().ToString(), "frames.txt line 5"))
      << reader.status();
  // A frame file linked to itself.
  testing::WriteText(dir / "seq/frames.txt",
                     "# tick timestamp_s\n0 0.0\n1 0.1\n2 0.2\n");
  fs::remove(dir / "seq/cam0/depth/000001.png");
  fs::create_symlink("000001.png", dir / "seq/cam0/depth/000001.png");
  reader = OpenDataset(dir / "seq", {});
  ASSERT_FALSE(reader.ok());
  EXPECT_TRUE(
      Contains(reader.status().ToString(), dir / "seq/cam0/depth/000001.png: "))
      << reader.status();
  EXPECT_TRUE(Contains(reader.status().ToString(), "symbolic links"))
      << reader.status();
  // A PNG cut in half.
  fs::remove(dir / "seq/cam0/depth/000001.png");
  const std::string color = dir / "seq/cam0/color/000002.png";
  const std::string bytes = ReadBytes(color);
  ASSERT_GT(bytes.size(), 40u);
  testing::WriteText(color, bytes.substr(0, bytes.size() / 2));
  testing::WriteText(dir / "seq/cam0/depth/000001.png",
                     ReadBytes(dir / "seq/cam0/depth/000000.png"));
  reader = OpenDataset(dir / "seq", {});
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), StatusCode::kDataLoss);
  EXPECT_TRUE(Contains(reader.status().ToString(), color + ": truncated PNG"))
      << reader.status();
  EXPECT_TRUE(Contains(reader.status().ToString(), "frames.txt line 4"))
      << reader.status();
  testing::WriteText(color, bytes);
  // An empty image file.
  fs::remove(dir / "seq/cam0/depth/000001.png");
  testing::WriteText(dir / "seq/cam0/depth/000001.png", "");
  reader = OpenDataset(dir / "seq", {});
  ASSERT_FALSE(reader.ok());
  EXPECT_TRUE(Contains(reader.status().ToString(), "000001.png: empty file"))
      << reader.status();
}

}  // namespace
}  // namespace rir
