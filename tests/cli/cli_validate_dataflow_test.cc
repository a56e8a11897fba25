// `rir validate` on graphs/train.yaml wired wrongly: the second-pass port
// left unconnected, a trajectory of another source, a place manifest fed
// the records of the wrong writer. Each is rejected with the graph file and
// the line of the offending entry; the shipped graph passes.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/cli/cli_runner.h"

namespace rir::cli_test {
namespace {

const std::string kTrain = std::string(RIR_SOURCE_DIR) + "/graphs/train.yaml";

bool Contains(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

// 1-based line of the first occurrence of `needle` in `text`.
int LineOf(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  if (at == std::string::npos) return -1;
  int line = 1;
  for (size_t i = 0; i < at; ++i) line += text[i] == '\n';
  return line;
}

class ValidateDataflowTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("rir_validate_dataflow");
    train_ = ReadFileOrEmpty(kTrain);
    ASSERT_FALSE(train_.empty()) << kTrain;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Writes train.yaml with `from` replaced by `to` (which must occur) and
  // validates it; returns the result, and the file in *path.
  RunResult ValidateEdited(const std::string& from, const std::string& to,
                           std::string* text, std::string* path) {
    *text = train_;
    const size_t at = text->find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text->replace(at, from.size(), to);
    *path = dir_ + "/train_edited.yaml";
    WriteFileOrDie(*path, *text);
    return RunRir({"validate", *path});
  }

  std::string dir_;
  std::string train_;
};

TEST_F(ValidateDataflowTest, ShippedTrainingGraphPasses) {
  RunResult r = RunRir({"validate", kTrain});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(ValidateDataflowTest, UnconnectedSequenceIsRejectedWithItsLine) {
  std::string text, path;
  RunResult r = ValidateEdited(
      "inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base}",
      "inputs: {RIG: rig, TRAJECTORY: world_from_base}", &text, &path);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  const int line = LineOf(text, "  - name: select");
  EXPECT_TRUE(Contains(r.err, path + ":" + std::to_string(line) + ":"))
      << r.err;
  EXPECT_TRUE(Contains(r.err, "required input port SEQUENCE")) << r.err;
}

TEST_F(ValidateDataflowTest, SequenceOfAnotherSourceIsRejected) {
  std::string text, path;
  const std::string other =
      "  - name: other_frames\n"
      "    type: sources/RigSequence\n"
      "    outputs: {SEQUENCE: other_sequence}\n"
      "    params: {path: \"${input}\"}\n"
      "  - name: select\n";
  RunResult r = ValidateEdited("  - name: select\n", other, &text, &path);
  ASSERT_EQ(r.exit_code, 0) << r.err;  // added, not yet used
  text.replace(text.find("inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY"),
               std::string("inputs: {SEQUENCE: sequence").size(),
               "inputs: {SEQUENCE: other_sequence");
  WriteFileOrDie(path, text);
  r = RunRir({"validate", path});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  const int line = LineOf(text, "inputs: {SEQUENCE: other_sequence");
  // RIG and TRAJECTORY both come from SfM on the other source's frames.
  EXPECT_TRUE(Contains(r.err, path + ":" + std::to_string(line) + ":"))
      << r.err;
  EXPECT_TRUE(Contains(r.err,
                       "input TRAJECTORY (from 'sfm') descends from "
                       "'frames', but SEQUENCE comes from "
                       "'other_frames'"))
      << r.err;
  EXPECT_TRUE(Contains(r.err, "input RIG")) << r.err;
}

TEST_F(ValidateDataflowTest, ManifestFedTheWrongRecordsIsRejected) {
  std::string text, path;
  RunResult r =
      ValidateEdited("LABELS: label_files, SFM: sfm_files",
                     "LABELS: top_view_file, SFM: sfm_files", &text, &path);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  const int line = LineOf(text, "LABELS: top_view_file");
  EXPECT_TRUE(Contains(r.err, path + ":" + std::to_string(line) + ":"))
      << r.err;
  EXPECT_TRUE(Contains(r.err,
                       "input LABELS needs artifact records of kind "
                       "labels, instances, but 'select'.ARTIFACTS "
                       "lists only top_view"))
      << r.err;
}

}  // namespace
}  // namespace rir::cli_test
