// `rir convert` writes its output folder completely or not at all: on the
// real 7-Scenes sample with one frame broken three ways (a depth PNG cut in
// half, a colour image of another size, a frame file linked to itself), the
// command fails, DST does not appear (or an old DST with --overwrite stays
// as it was), no partial folder is left beside it, and `rir info DST` fails.
// The source is a folder of symlinks to the sample plus the broken file.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "tests/cli/cli_runner.h"

namespace rir::cli_test {
namespace {

namespace fs = std::filesystem;

bool Contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

std::string SampleDir() {
  const char* dir = std::getenv("RIR_DATA_DIR");
  return dir ? std::string(dir) + "/7scenes-redkitchen-a" : "";
}

// The 13th frame of the sample (frames 8..57): 12 good frames precede it.
constexpr char kBroken[] = "frame-000020";

enum class Break { kTruncatedDepth, kOtherSizeColor, kSelfLinkedDepth };

class ConvertAtomic : public ::testing::Test {
 protected:
  void SetUp() override {
    sample_ = SampleDir();
    if (sample_.empty() || !fs::exists(sample_)) {
      GTEST_SKIP() << "real data not found: set RIR_DATA_DIR to "
                      "shared/data/real (looked for "
                   << sample_ << ")";
    }
    dir_ = MakeTempDir("rir_cli_convert_atomic_");
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }

  // A copy of the sample (symlinks) with frame kBroken broken as `how`.
  std::string BrokenSource(Break how) {
    const std::string src = dir_ + "/src";
    fs::create_directories(src);
    for (const fs::directory_entry& e : fs::directory_iterator(sample_)) {
      fs::create_symlink(e.path(), src + "/" + e.path().filename().string());
    }
    const std::string depth = src + "/" + kBroken + ".depth.png";
    const std::string color = src + "/" + kBroken + ".color.png";
    switch (how) {
      case Break::kTruncatedDepth: {
        const std::string bytes = ReadFileOrEmpty(depth);
        EXPECT_GT(bytes.size(), 1000u);
        fs::remove(depth);
        WriteFileOrDie(depth, bytes.substr(0, bytes.size() / 2));
        break;
      }
      case Break::kOtherSizeColor: {
        const cv::Mat image = cv::imread(color, cv::IMREAD_UNCHANGED);
        EXPECT_EQ(image.cols, 640);
        cv::Mat small;
        cv::resize(image, small, cv::Size(320, 240));
        fs::remove(color);
        EXPECT_TRUE(cv::imwrite(color, small));
        break;
      }
      case Break::kSelfLinkedDepth:
        fs::remove(depth);
        fs::create_symlink(fs::path(depth).filename(), depth);
        break;
    }
    return src;
  }

  // Names in dir_ that start with "dst" other than "dst" itself: partial or
  // set-aside folders a writer left behind.
  std::vector<std::string> Leftovers() const {
    std::vector<std::string> names;
    for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("dst", 0) == 0 && name != "dst") names.push_back(name);
    }
    return names;
  }

  void ExpectFailsAndLeavesNoDst(Break how, const std::string& what) {
    const std::string src = BrokenSource(how);
    const std::string dst = dir_ + "/dst";
    const RunResult r = RunRir({"convert", "--quiet", src, dst});
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_TRUE(Contains(r.err, std::string(kBroken) + "." + what)) << r.err;
    EXPECT_FALSE(fs::exists(fs::symlink_status(dst))) << dst;
    EXPECT_EQ(Leftovers(), std::vector<std::string>{});
    const RunResult info = RunRir({"info", dst});
    EXPECT_NE(info.exit_code, 0) << info.out;
  }

  void ExpectOverwriteKeepsOldDst(Break how) {
    const std::string dst = dir_ + "/dst";
    // A good 4-frame sequence to be overwritten.
    const RunResult good =
        RunRir({"convert", "--quiet", "--last", "3", sample_, dst});
    ASSERT_EQ(good.exit_code, 0) << good.err;
    const std::string src = BrokenSource(how);
    const RunResult r = RunRir({"convert", "--quiet", "--overwrite", src, dst});
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_EQ(Leftovers(), std::vector<std::string>{});
    const RunResult info = RunRir({"info", dst});
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_TRUE(Contains(info.out, "frames:       4\n")) << info.out;
  }

  std::string sample_;
  std::string dir_;
};

TEST_F(ConvertAtomic, TruncatedDepthLeavesNoDataset) {
  ExpectFailsAndLeavesNoDst(Break::kTruncatedDepth, "depth.png");
}

TEST_F(ConvertAtomic, FrameOfAnotherSizeLeavesNoDataset) {
  ExpectFailsAndLeavesNoDst(Break::kOtherSizeColor, "");
}

TEST_F(ConvertAtomic, SelfLinkedFrameLeavesNoDataset) {
  ExpectFailsAndLeavesNoDst(Break::kSelfLinkedDepth, "depth.png");
}

TEST_F(ConvertAtomic, FailedOverwriteKeepsTheOldSequence) {
  ExpectOverwriteKeepsOldDst(Break::kTruncatedDepth);
}

TEST_F(ConvertAtomic, FailedOverwriteOfOtherSizeKeepsTheOldSequence) {
  ExpectOverwriteKeepsOldDst(Break::kOtherSizeColor);
}

TEST_F(ConvertAtomic, FailedOverwriteOfSelfLinkKeepsTheOldSequence) {
  ExpectOverwriteKeepsOldDst(Break::kSelfLinkedDepth);
}

TEST_F(ConvertAtomic, GoodConvertAndOverwriteReplaceTheFolderWhole) {
  const std::string dst = dir_ + "/dst";
  const RunResult first =
      RunRir({"convert", "--quiet", "--last", "5", sample_, dst});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_TRUE(Contains(first.out, "wrote 6 frames")) << first.out;
  EXPECT_FALSE(fs::exists(dst + "/.unfinished"));
  const RunResult second = RunRir(
      {"convert", "--quiet", "--overwrite", "--last", "2", sample_, dst});
  ASSERT_EQ(second.exit_code, 0) << second.err;
  const RunResult info = RunRir({"info", dst});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_TRUE(Contains(info.out, "frames:       3\n")) << info.out;
  // The old sequence's frames 3..5 went with it.
  EXPECT_FALSE(fs::exists(dst + "/cam0/color/000003.png"));
  EXPECT_TRUE(fs::exists(dst + "/cam0/color/000002.png"));
  EXPECT_EQ(Leftovers(), std::vector<std::string>{});
  // A folder holding other files is not a rig sequence to write over.
  const std::string other = dir_ + "/dst_notes";
  fs::create_directories(other);
  WriteFileOrDie(other + "/notes.txt", "mine\n");
  const RunResult refused = RunRir(
      {"convert", "--quiet", "--overwrite", "--last", "1", sample_, other});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_TRUE(Contains(refused.err, "holds files but no rig sequence"))
      << refused.err;
  EXPECT_EQ(ReadFileOrEmpty(other + "/notes.txt"), "mine\n");
}

}  // namespace
}  // namespace rir::cli_test
