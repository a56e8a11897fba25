// core/WriteText through NodeRunner: line formats, append, side values,
// errors, and that the file is complete after a failed tick.

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"

namespace rir {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class WriteTextTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load("core", NodeRegistry::Global());
    ASSERT_TRUE(info.ok()) << info.status();
  }
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rir_write_text_" + std::to_string(::getpid()) + "_" +
            testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Yaml(const std::string& params) const {
    return "type: core/WriteText\nparams: {path: \"" +
           (dir_ / "out.txt").string() + "\"" + params + "}\n";
  }
  fs::path out() const { return dir_ / "out.txt"; }

  fs::path dir_;
};

TEST_F(WriteTextTest, WritesOneLinePerPacketInTickOrder) {
  NodeRunner runner(Yaml(", with_tick: true"));
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  // Given out of order: the file follows the ticks.
  runner.AddInput("VALUES", Packet::Make<int64_t>(20, 1, 0.0));
  runner.AddInput("VALUES", Packet::Make<int64_t>(-7, 0, 0.0));
  runner.AddInput("VALUES", Packet::Make<int64_t>(30, 5, 0.0));
  Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  // The missing parent folder was created.
  EXPECT_EQ(ReadFile(out()), "0 -7\n1 20\n5 30\n");
  EXPECT_DOUBLE_EQ(runner.counters().at("lines"), 3.0);
  // Nothing but the file is left in the folder (no temp files).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), {}), 1);
}

TEST_F(WriteTextTest, FormatsDoublesStringsAndBools) {
  NodeRunner runner(Yaml(", precision: 3"));
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  runner.AddInput("VALUES", Packet::Make<double>(3.14159, 0, 0.0));
  runner.AddInput("VALUES", Packet::Make<std::string>("two\nlines", 1, 0.0));
  runner.AddInput("VALUES", Packet::Make<bool>(true, 2, 0.0));
  runner.AddInput("VALUES", Packet::Make<double>(-0.000123456, 3, 0.0));
  ASSERT_TRUE(runner.Run().ok());
  EXPECT_EQ(ReadFile(out()), "3.14\ntwo\\nlines\ntrue\n-0.000123\n");
}

TEST_F(WriteTextTest, AppendKeepsExistingContent) {
  fs::create_directories(dir_);
  std::ofstream(out()) << "earlier run";  // no trailing newline
  NodeRunner runner(Yaml(", append: true"));
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  runner.AddInput("VALUES", Packet::Make<std::string>("now", 0, 0.0));
  ASSERT_TRUE(runner.Run().ok());
  EXPECT_EQ(ReadFile(out()), "earlier run\nnow\n");
}

TEST_F(WriteTextTest, WithoutAppendTheFileIsReplaced) {
  fs::create_directories(dir_);
  std::ofstream(out()) << "old\n";
  NodeRunner runner(Yaml(""));
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  runner.AddInput("VALUES", Packet::Make<int64_t>(1, 0, 0.0));
  ASSERT_TRUE(runner.Run().ok());
  EXPECT_EQ(ReadFile(out()), "1\n");
}

TEST_F(WriteTextTest, SideValueIsWrittenAsFirstLine) {
  NodeRunner runner(Yaml(""));
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  runner.SetSide("VALUE", Packet::Make<int64_t>(42));
  Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  EXPECT_EQ(ReadFile(out()), "42\n");
}

TEST_F(WriteTextTest, UnsupportedTypeFailsAndLeavesTheFileUntouched) {
  fs::create_directories(dir_);
  std::ofstream(out()) << "previous result\n";
  NodeRunner runner(Yaml(""));
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  runner.AddInput("VALUES", Packet::Make<int64_t>(1, 0, 0.0));
  runner.AddInput("VALUES",
                  Packet::Make<std::vector<double>>({1.0, 2.0}, 1, 0.0));
  Status run = runner.Run();
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.code(), StatusCode::kInvalidArgument);
  const std::string message = run.ToString();
  EXPECT_NE(message.find("std.vector<double>"), std::string::npos) << run;
  EXPECT_NE(message.find("VALUES: tick 1"), std::string::npos) << run;
  // No half-written result replaced the earlier one.
  EXPECT_EQ(ReadFile(out()), "previous result\n");
}

TEST_F(WriteTextTest, SideValueComesBeforeStreamLines) {
  NodeRunner runner(Yaml(""));
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  runner.SetSide("VALUE", Packet::Make<std::string>("header"));
  runner.AddInput("VALUES", Packet::Make<double>(0.5, 0, 0.0));
  ASSERT_TRUE(runner.Run().ok());
  EXPECT_EQ(ReadFile(out()), "header\n0.5\n");
  EXPECT_DOUBLE_EQ(runner.counters().at("lines"), 2.0);
}

TEST_F(WriteTextTest, NothingConnectedFailsInOpen) {
  NodeRunner runner(Yaml(""));
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  Status run = runner.Run();
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(run.ToString().find("VALUES"), std::string::npos) << run;
  EXPECT_FALSE(fs::exists(out()));
}

TEST_F(WriteTextTest, PathIsRequired) {
  NodeRunner runner("type: core/WriteText\n");
  ASSERT_FALSE(runner.status().ok());
  EXPECT_NE(runner.status().ToString().find("path"), std::string::npos)
      << runner.status();
}

}  // namespace
}  // namespace rir
