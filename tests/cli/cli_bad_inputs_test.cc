// The bad-input table: every way a user (or a hostile file) can hand the
// command line a broken graph, dataset, rig, place or bundle, each run as a
// child process. Every case must end with a usage/validation (2) or run (1)
// exit code — never a signal, never 0 — with a message that names the file
// (and line or key where there is one) and says what is wrong, and must not
// touch a file it was not asked to write (a sentinel beside the input is
// checked after each case).
//
// With RIR_BAD_INPUTS_TABLE=FILE the test also writes the table it ran as
// Markdown (case, command, exit code, first line of the message).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli/bad_input_cases.h"
#include "tests/cli/cli_runner.h"

namespace rir::cli_test {
namespace {

namespace fs = std::filesystem;

bool Contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

std::string Substitute(std::string s, const std::string& dir) {
  for (size_t at = s.find('@'); at != std::string::npos;
       at = s.find('@', at + dir.size())) {
    s.replace(at, 1, dir);
  }
  return s;
}

// The first non-blank line (a progress line may leave a blank one first).
std::string FirstLine(const std::string& text) {
  const size_t start = text.find_first_not_of("\r\n ");
  if (start == std::string::npos) return "";
  std::string line = text.substr(start, text.find('\n', start) - start);
  if (line.size() > 160) line = line.substr(0, 157) + "...";
  return line;
}

// A good 3-frame, one-camera rig sequence at `dir` (16x12 px), which the
// cases copy and then break.
void WriteGoodSequence(const std::string& dir) {
  WriteFileOrDie(dir + "/rig.yaml", kGoodRigYaml);
  WriteFileOrDie(dir + "/frames.txt", "0 0.0\n1 0.1\n2 0.2\n");
  WriteFileOrDie(dir + "/groundtruth.txt",
                 "0.0 0 0 0 0 0 0 1\n0.1 0.05 0 0 0 0 0 1\n"
                 "0.2 0.1 0 0 0 0 0 1\n");
  fs::create_directories(dir + "/cam0/color");
  fs::create_directories(dir + "/cam0/depth");
  for (int t = 0; t < 3; ++t) {
    char stem[16];
    std::snprintf(stem, sizeof(stem), "%06d.png", t);
    cv::Mat color(12, 16, CV_8UC3, cv::Scalar(40 * t, 90, 200));
    cv::Mat depth(12, 16, CV_16UC1, cv::Scalar(1500 + 10 * t));
    ASSERT_TRUE(cv::imwrite(dir + "/cam0/color/" + stem, color));
    ASSERT_TRUE(cv::imwrite(dir + "/cam0/depth/" + stem, depth));
  }
}

void ApplyEdit(const std::string& dir, const FileEdit& e) {
  const std::string path = dir + "/" + e.path;
  switch (e.kind) {
    case FileEdit::kWrite:
      WriteFileOrDie(path, Substitute(e.text, dir));
      break;
    case FileEdit::kRemove:
      fs::remove_all(path);
      break;
    case FileEdit::kTruncateHalf: {
      const auto size = fs::file_size(path);
      fs::resize_file(path, size / 2);
      break;
    }
    case FileEdit::kMkdir:
      fs::create_directories(path);
      break;
    case FileEdit::kSymlink:
      fs::remove_all(path);
      fs::create_symlink(Substitute(e.text, dir), path);
      break;
  }
}

class BadInputs : public ::testing::Test {
 protected:
  void SetUp() override { root_ = MakeTempDir("rir_bad_inputs_"); }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  std::string root_;
};

TEST_F(BadInputs, EveryCaseFailsCleanlyNamingTheFileAndLosesNothing) {
  const std::vector<BadInputCase> cases = AllBadInputCases();
  ASSERT_GE(cases.size(), 46u);
  std::ostringstream table;
  table << "| # | area | case | command | exit | message |\n"
        << "|---|---|---|---|---|---|\n";
  int index = 0;
  for (const BadInputCase& c : cases) {
    ++index;
    SCOPED_TRACE(c.name);
    const std::string dir = root_ + "/case" + std::to_string(index);
    fs::create_directories(dir);
    if (c.needs_sequence) WriteGoodSequence(dir + "/seq");
    for (const FileEdit& e : c.edits) ApplyEdit(dir, e);
    // The sentinel: a file no case may change.
    const std::string sentinel = dir + "/keep.txt";
    WriteFileOrDie(sentinel, "human work\n");

    std::vector<std::string> args;
    for (const std::string& a : c.args) args.push_back(Substitute(a, dir));
    const RunResult r = RunRir(args);
    const std::string err = r.err + r.out;
    EXPECT_TRUE(r.exit_code == c.exit_code)
        << r.command << "\nexit " << r.exit_code << " (want " << c.exit_code
        << ")\n"
        << err;
    EXPECT_FALSE(Contains(err, "internal error")) << r.command << "\n" << err;
    EXPECT_FALSE(Contains(err, "terminate called")) << r.command << "\n" << err;
    for (const std::string& want : c.message) {
      EXPECT_TRUE(Contains(err, Substitute(want, dir)))
          << r.command << "\nmissing: " << Substitute(want, dir) << "\n"
          << err;
    }
    for (const std::string& absent : c.must_not_exist) {
      EXPECT_FALSE(fs::exists(Substitute(absent, dir)))
          << r.command << " left " << Substitute(absent, dir);
    }
    EXPECT_EQ(ReadFileOrEmpty(sentinel), "human work\n") << r.command;

    std::string shown = r.command;
    const std::string bin = std::string(RIR_CLI_BINARY);
    if (shown.rfind(bin, 0) == 0) shown = "rir" + shown.substr(bin.size());
    for (size_t at = shown.find(dir); at != std::string::npos;
         at = shown.find(dir)) {
      shown.replace(at, dir.size(), "D");
    }
    std::string message = FirstLine(r.err.empty() ? r.out : r.err);
    for (size_t at = message.find(dir); at != std::string::npos;
         at = message.find(dir)) {
      message.replace(at, dir.size(), "D");
    }
    for (std::string* s : {&shown, &message}) {
      for (size_t at = s->find('|'); at != std::string::npos;
           at = s->find('|', at + 2)) {
        s->replace(at, 1, "\\|");
      }
    }
    table << "| " << index << " | " << c.area << " | " << c.name << " | `"
          << shown << "` | " << r.exit_code << " | " << message << " |\n";
  }
  if (const char* out = std::getenv("RIR_BAD_INPUTS_TABLE")) {
    std::ofstream(out) << table.str();
  }
}

}  // namespace
}  // namespace rir::cli_test
