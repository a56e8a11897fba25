// A node that throws fails the run with an error naming the node and the
// exception's message, the run report written afterwards carries that
// failure, and what a writer completed before the throw stays on disk
// intact: a throwing stream node, a throwing collector and a throwing
// writer, each at 1, 2 and 4 threads.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "engine/runtime/report.h"
#include "engine/runtime/scheduler.h"
#include "engine/runtime/scheduler_test_nodes.h"

namespace rir::sched_test {
namespace {

namespace fs = std::filesystem;

std::string TickFile(int64_t tick) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06lld.txt", static_cast<long long>(tick));
  return name;
}

// Writer: one file per tick (FOLDER/NNNNNN.txt, "tick value"), each written
// atomically, and at Close an index of the ticks written (FOLDER/index.txt),
// like the writers of datasets and place folders. Throws at `fail_at`.
class WriteTicks : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/WriteTicks", "Writes one file per tick.");
    c.Input(StreamPort<int64_t>("IN", "numbers"));
    c.params.Path("folder", "", "output folder").Required();
    c.params.Int("fail_at", -1, "tick at which to throw (-1: never)");
    return c;
  }
  Status Open(NodeContext& ctx) override {
    folder_ = ctx.params().GetString("folder");
    std::error_code ec;
    fs::create_directories(folder_, ec);
    if (ec) return InternalError("cannot create " + folder_);
    return Status::Ok();
  }
  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const int64_t* x, ctx.Input<int64_t>("IN"));
    if (ctx.tick() == ctx.params().GetInt("fail_at")) {
      throw std::runtime_error("disk full at tick " +
                               std::to_string(ctx.tick()));
    }
    RIR_RETURN_IF_ERROR(WriteFileAtomically(
        folder_ + "/" + TickFile(ctx.tick()),
        std::to_string(ctx.tick()) + " " + std::to_string(*x) + "\n"));
    written_.push_back(ctx.tick());
    return Status::Ok();
  }
  Status Close(NodeContext&) override {
    std::string index;
    for (int64_t t : written_) index += TickFile(t) + "\n";
    return WriteFileAtomically(folder_ + "/index.txt", index);
  }

 private:
  std::string folder_;
  std::vector<int64_t> written_;
};

// Collector that throws once the stream has ended.
class ThrowCollect : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/ThrowCollect", "Throws after collecting.");
    c.Input(StreamPort<int64_t>("IN", "numbers").Collect());
    return c;
  }
  Status Process(NodeContext& ctx) override {
    throw std::runtime_error("collector broke after " +
                             std::to_string(ctx.Collected("IN").size()) +
                             " packets");
  }
};

NodeRegistry& Registry() {
  static NodeRegistry* registry = [] {
    auto* r = new NodeRegistry();
    for (Status s : {r->Register<Count>(), r->Register<Work>(),
                     r->Register<WriteTicks>(), r->Register<ThrowCollect>()}) {
      if (!s.ok()) ADD_FAILURE() << s;
    }
    return r;
  }();
  return *registry;
}

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class ThrowTest : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    std::string name =
        ::testing::UnitTest::GetInstance()->current_test_info()->name();
    for (char& c : name) {
      if (c == '/') c = '_';  // parameterised names end in "/N"
    }
    // The process id keeps concurrent runs of this binary (sanitizer
    // builds) apart.
    dir_ = fs::path(::testing::TempDir()) /
           ("rir_throw_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `yaml` (FOLDER in it replaced by the writer's folder), writes the
  // run report as `rir run` does after a failed run, and returns the status.
  Status Run(std::string yaml) {
    const std::string folder = (dir_ / "out").string();
    for (size_t at; (at = yaml.find("FOLDER")) != std::string::npos;) {
      yaml.replace(at, 6, folder);
    }
    GetProbe().Reset();
    Diagnostics diags;
    config_ = ParseGraphString(yaml, "throw.yaml", &diags);
    if (diags.empty()) graph_ = ValidateGraph(config_, Registry(), &diags);
    if (!diags.empty()) {
      ADD_FAILURE() << diags.ToString();
      return diags.ToStatus();
    }
    RunOptions options;
    options.threads = GetParam();
    const Status status = RunGraph(graph_, options, &report_);
    const Status written = report_.WriteJson((dir_ / "report.json").string());
    EXPECT_TRUE(written.ok()) << written;
    return status;
  }

  // The report on disk: its status and the names of its nodes.
  void ExpectReportedFailure(const Status& status) {
    const nlohmann::json report =
        nlohmann::json::parse(ReadAll(dir_ / "report.json"));
    EXPECT_EQ(report.at("status").get<std::string>(), status.ToString());
    std::set<std::string> names;
    for (const auto& node : report.at("nodes")) {
      names.insert(node.at("name").get<std::string>());
    }
    for (const NodeConfig& node : config_.nodes) {
      EXPECT_TRUE(names.count(node.name)) << node.name << " not in report";
    }
  }

  // The writer's folder holds exactly ticks 0 .. n-1, each intact, and an
  // index that lists them: no file of a later tick, no temp file left.
  void ExpectTickFiles(int64_t n, int64_t factor) {
    const fs::path out = dir_ / "out";
    std::set<std::string> expected = {"index.txt"};
    std::string index;
    for (int64_t t = 0; t < n; ++t) {
      expected.insert(TickFile(t));
      index += TickFile(t) + "\n";
      EXPECT_EQ(ReadAll(out / TickFile(t)),
                std::to_string(t) + " " + std::to_string(t * factor) + "\n");
    }
    std::set<std::string> present;
    for (const auto& entry : fs::directory_iterator(out)) {
      present.insert(entry.path().filename().string());
    }
    EXPECT_EQ(present, expected);
    EXPECT_EQ(ReadAll(out / "index.txt"), index);
  }

  fs::path dir_;
  GraphConfig config_;
  ValidatedGraph graph_;
  RunReport report_;
};

bool Contains(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

TEST_P(ThrowTest, ThrowingStreamNodeKeepsTheWrittenPrefix) {
  const Status status = Run(R"(graph: stream_throws
nodes:
  - {name: src, type: test/Count, outputs: {OUT: raw}, params: {count: 40}}
  - name: work
    type: test/Work
    inputs: {IN: raw}
    outputs: {OUT: w}
    params: {factor: 3, work: 5, fail_at: 17, fail_how: throw}
  - {name: write, type: test/WriteTicks, inputs: {IN: w}, params: {folder: FOLDER}}
)");
  EXPECT_EQ(status.code(), StatusCode::kInternal);
  EXPECT_EQ(status.ToString(),
            "node 'work' (type test/Work): tick 17: Process threw: boom at 17");
  ExpectReportedFailure(status);
  ExpectTickFiles(17, 3);
}

TEST_P(ThrowTest, ThrowingCollectorKeepsEveryWrittenFile) {
  const Status status = Run(R"(graph: collector_throws
nodes:
  - {name: src, type: test/Count, outputs: {OUT: raw}, params: {count: 25}}
  - {name: write, type: test/WriteTicks, inputs: {IN: raw}, params: {folder: FOLDER}}
  - {name: collect, type: test/ThrowCollect, inputs: {IN: raw}}
)");
  EXPECT_EQ(status.code(), StatusCode::kInternal);
  EXPECT_TRUE(Contains(status.ToString(), "node 'collect'")) << status;
  EXPECT_TRUE(Contains(status.ToString(), "collector broke after 25 packets"))
      << status;
  ExpectReportedFailure(status);
  ExpectTickFiles(25, 1);
}

TEST_P(ThrowTest, ThrowingWriterKeepsWhatItCompleted) {
  const Status status = Run(R"(graph: writer_throws
nodes:
  - {name: src, type: test/Count, outputs: {OUT: raw}, params: {count: 30}}
  - name: work
    type: test/Work
    inputs: {IN: raw}
    outputs: {OUT: w}
    params: {factor: 2, work: 5}
  - name: write
    type: test/WriteTicks
    inputs: {IN: w}
    params: {folder: FOLDER, fail_at: 11}
)");
  EXPECT_EQ(status.code(), StatusCode::kInternal);
  EXPECT_EQ(status.ToString(),
            "node 'write' (type test/WriteTicks): tick 11: Process threw: "
            "disk full at tick 11");
  ExpectReportedFailure(status);
  ExpectTickFiles(11, 2);
}

INSTANTIATE_TEST_SUITE_P(Threads, ThrowTest, ::testing::Values(1, 2, 4));

}  // namespace
}  // namespace rir::sched_test
