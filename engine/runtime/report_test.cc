// Run report JSON and timing table, the atomic writer, the Chrome trace and
// the progress line.

#include "engine/runtime/report.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/runtime/progress.h"
#include "engine/runtime/scheduler_test_nodes.h"
#include "engine/runtime/trace.h"

namespace rir::sched_test {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("rir_report_test_" + std::to_string(::getpid()) + "_" +
             std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

constexpr char kGraph[] = R"(graph: reported
args:
  n: {default: "25", doc: "ticks"}
nodes:
  - {name: src, type: test/Count, outputs: {OUT: raw}, params: {count: "${n}"}}
  - {name: work, type: test/Work, inputs: {IN: raw}, outputs: {OUT: w},
     params: {factor: 3, work: 2}}
  - {name: sum, type: test/Sum, inputs: {IN: w}}
)";

TEST(ReportTest, JsonHasEveryField) {
  Harness h;
  RunOptions options;
  options.threads = 2;
  ASSERT_TRUE(h.Run(kGraph, options).ok()) << h.report.status;
  nlohmann::json j = nlohmann::json::parse(h.report.ToJson());
  EXPECT_EQ(j["graph"], "reported");
  EXPECT_EQ(j["graph_file"], "test.yaml");
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["threads"], 2);
  EXPECT_EQ(j["ticks"], 25);
  EXPECT_GT(j["wall_s"].get<double>(), 0);
  EXPECT_GT(j["peak_rss_bytes"].get<int64_t>(), 0);
  EXPECT_EQ(j["args"]["n"], "25");
  EXPECT_EQ(j["params"]["work"]["factor"], "3");
  EXPECT_EQ(j["params"]["src"]["count"], "25");
  ASSERT_EQ(j["nodes"].size(), 3u);
  const nlohmann::json& work = j["nodes"][1];
  EXPECT_EQ(work["name"], "work");
  EXPECT_EQ(work["type"], "test/Work");
  EXPECT_EQ(work["calls"], 25);
  EXPECT_EQ(work["packets_in"], 25);
  EXPECT_EQ(work["packets_out"], 25);
  EXPECT_EQ(work["dropped_ticks"], 0);
  EXPECT_EQ(work["counters"]["values"], 25.0);
  for (const char* key : {"total_s", "median_s", "p95_s", "max_s"}) {
    EXPECT_GE(work[key].get<double>(), 0) << key;
  }
  EXPECT_LE(work["median_s"].get<double>(), work["p95_s"].get<double>());
  EXPECT_LE(work["p95_s"].get<double>(), work["max_s"].get<double>());
  EXPECT_LE(work["max_s"].get<double>(), work["total_s"].get<double>());
  EXPECT_EQ(j["nodes"][2]["counters"]["packets"], 25.0);

  std::string table = h.report.TimingTable();
  for (const char* needle : {"node", "work", "src", "sum", "25 ticks"}) {
    EXPECT_NE(table.find(needle), std::string::npos) << needle << "\n" << table;
  }
}

std::string StatusGraph(int statuses) {
  return R"(graph: statuses
nodes:
  - {name: src, type: test/Count, outputs: {OUT: raw}, params: {count: "4"}}
  - {name: sum, type: test/Sum, inputs: {IN: raw},
     params: {statuses: ")" +
         std::to_string(statuses) + R"("}}
)";
}

TEST(ReportTest, StatusesAreKeptInOrderOneLineEachUpToTheCap) {
  Harness h;
  RunOptions options;
  options.progress = true;
  ::testing::internal::CaptureStderr();
  ASSERT_TRUE(h.Run(StatusGraph(3), options).ok()) << h.report.status;
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("/4 ticks"), std::string::npos) << err;
  EXPECT_NE(err.find(" | sum: step 2 (at 0s)"), std::string::npos) << err;
  EXPECT_EQ(err.find("hidden"), std::string::npos) << err;
  nlohmann::json j = nlohmann::json::parse(h.report.ToJson());
  EXPECT_FALSE(j["nodes"][0].contains("status")) << "src set none";
  const nlohmann::json& status = j["nodes"][1]["status"];
  ASSERT_EQ(status.size(), 3u) << status;
  EXPECT_EQ(status[0]["text"], "step 0") << "cut at the newline";
  EXPECT_EQ(status[2]["text"], "step 2");
  EXPECT_GE(status[0]["at_s"].get<double>(), 0.0);
  EXPECT_LE(status[0]["at_s"].get<double>(), status[2]["at_s"].get<double>());
  EXPECT_LE(status[2]["at_s"].get<double>(), j["wall_s"].get<double>());
  EXPECT_FALSE(j["nodes"][1].contains("status_dropped"));

  Harness many;
  ASSERT_TRUE(many.Run(StatusGraph(kMaxStatusEntries + 5)).ok())
      << many.report.status;
  j = nlohmann::json::parse(many.report.ToJson());
  EXPECT_EQ(j["nodes"][1]["status"].size(),
            static_cast<size_t>(kMaxStatusEntries));
  EXPECT_EQ(j["nodes"][1]["status"].back()["text"],
            "step " + std::to_string(kMaxStatusEntries - 1));
  EXPECT_EQ(j["nodes"][1]["status_dropped"], 5);
}

TEST(ReportTest, TimingsOfKnownDurations) {
  // 1..100 ms, shuffled: the order of calls must not matter.
  DurationStats d;
  for (int i = 100; i >= 1; --i) d.Add(((i * 37) % 100 + 1) * 1e-3);
  NodeStats s;
  FillTimings(d, &s);
  EXPECT_EQ(s.calls, 100);
  EXPECT_NEAR(s.total_s, 5.050, 1e-9);
  EXPECT_NEAR(s.median_s, 0.0505, 1e-12);
  EXPECT_NEAR(s.p95_s, 0.095, 1e-12);
  EXPECT_NEAR(s.max_s, 0.100, 1e-12);
  DurationStats one;
  one.Add(0.2);
  FillTimings(one, &s);
  EXPECT_EQ(s.calls, 1);
  EXPECT_EQ(s.median_s, 0.2);
  EXPECT_EQ(s.p95_s, 0.2);
  FillTimings(DurationStats(), &s);
  EXPECT_EQ(s.calls, 0);
  EXPECT_EQ(s.max_s, 0);
  EXPECT_EQ(nlohmann::json::parse(RunReport().ToJson())["status"], "not run");
}

TEST(ReportTest, WriteJsonIsAtomicAndCreatesFolders) {
  TempDir dir;
  RunReport r;
  r.graph_name = "g";
  fs::path path = dir.path() / "a" / "b" / "report.json";
  ASSERT_TRUE(r.WriteJson(path.string()).ok());
  EXPECT_EQ(nlohmann::json::parse(ReadAll(path))["graph"], "g");
  r.graph_name = "second";
  ASSERT_TRUE(r.WriteJson(path.string()).ok());
  EXPECT_EQ(nlohmann::json::parse(ReadAll(path))["graph"], "second");
  // No temp files are left beside it.
  int files = 0;
  for (const auto& e : fs::directory_iterator(path.parent_path())) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(ReportTest, WriteFileAtomicallyNamesTheBadPath) {
  TempDir dir;
  fs::path file = dir.path() / "plain_file";
  ASSERT_TRUE(WriteFileAtomically(file.string(), "x").ok());
  // A folder cannot be created under a regular file.
  std::string bad = (file / "sub" / "out.json").string();
  Status status = WriteFileAtomically(bad, "y");
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.ToString().find(bad), std::string::npos) << status;
  EXPECT_EQ(ReadAll(file), "x");
  EXPECT_FALSE(WriteFileAtomically("", "y").ok());
}

TEST(TraceTest, OneCompleteEventPerCall) {
  TempDir dir;
  Harness h;
  RunOptions options;
  options.threads = 2;
  options.trace_path = (dir.path() / "trace.json").string();
  ASSERT_TRUE(h.Run(kGraph, options).ok()) << h.report.status;
  nlohmann::json j = nlohmann::json::parse(ReadAll(options.trace_path));
  ASSERT_TRUE(j["traceEvents"].is_array());
  std::map<std::string, int> process_calls;
  std::set<int64_t> work_ticks;
  std::set<int> threads;
  for (const nlohmann::json& e : j["traceEvents"]) {
    if (e["ph"] == "M") continue;
    ASSERT_EQ(e["ph"], "X");
    EXPECT_GE(e["dur"].get<double>(), 0);
    EXPECT_GE(e["ts"].get<double>(), 0);
    threads.insert(e["tid"].get<int>());
    if (e["cat"] == "Process") {
      ++process_calls[e["name"]];
      if (e["name"] == "work") work_ticks.insert(e["args"]["tick"].get<int>());
    }
  }
  EXPECT_EQ(process_calls["src"], h.Stats("src")->calls);
  EXPECT_EQ(process_calls["work"], 25);
  EXPECT_EQ(process_calls["sum"], 1);
  EXPECT_EQ(work_ticks.size(), 25u);
  EXPECT_EQ(*work_ticks.rbegin(), 24);
  // Workers are numbered from 1; 0 is the thread that called RunGraph.
  EXPECT_GE(*threads.begin(), 0);
  EXPECT_LE(*threads.rbegin(), 2);
}

TEST(ProgressTest, FormatsTicksRateAndEta) {
  EXPECT_EQ(FormatProgress(50, 200, 10.0),
            "50/200 ticks  5.0 ticks/s  ETA 30s");
  EXPECT_EQ(FormatProgress(50, 0, 10.0), "50 ticks  5.0 ticks/s");
  EXPECT_EQ(FormatProgress(0, 10, 0.0), "0/10 ticks");
  EXPECT_EQ(FormatDuration(66), "1m06s");
  EXPECT_EQ(FormatDuration(7380), "2h03m");
}

// What was written to a tmpfile; closes it.
std::string ReadAndClose(std::FILE* out) {
  std::rewind(out);
  std::string text;
  char buf[256];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), out)) > 0) text.append(buf, n);
  std::fclose(out);
  return text;
}

TEST(ProgressTest, ThrottlesAndClearsTheLine) {
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  {
    ProgressLine line(out, /*min_interval_s=*/3600);
    line.Update(1, 10);
    line.Update(2, 10);  // within the interval: not drawn
    EXPECT_EQ(line.draws(), 1);
    line.Update(10, 10);  // the last tick is drawn whatever the interval
    EXPECT_EQ(line.draws(), 2);
    line.Finish();
  }
  const std::string text = ReadAndClose(out);
  EXPECT_EQ(text.rfind("\r1/10 ticks", 0), 0u) << text;
  EXPECT_EQ(text.find("2/10"), std::string::npos);
  EXPECT_NE(text.find("\r10/10 ticks"), std::string::npos) << text;
  EXPECT_NE(text.find("\r\033[K"), std::string::npos);
  // Nothing drawn, nothing to clear.
  std::FILE* quiet = std::tmpfile();
  { ProgressLine line(quiet); }
  EXPECT_EQ(std::ftell(quiet), 0);
  std::fclose(quiet);
}

TEST(ProgressTest, StatusIsDrawnAtOnceAfterTheTicks) {
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  {
    ProgressLine line(out, /*min_interval_s=*/3600);
    line.SetStatus("sfm: vocabulary");  // before any tick: the status alone
    line.Update(1, 10);                 // throttled: not drawn
    line.Update(2, 10);                 // throttled: not drawn
    line.SetStatus("sfm: pose graph");  // within the interval, drawn anyway
    EXPECT_EQ(line.draws(), 2);
    line.Finish();
  }
  const std::string text = ReadAndClose(out);
  EXPECT_EQ(text.rfind("\rsfm: vocabulary (at 0s)", 0), 0u) << text;
  // The status is drawn with the latest ticks, not the last drawn ones.
  const size_t ticks = text.find("\r2/10 ticks");
  ASSERT_NE(ticks, std::string::npos) << text;
  EXPECT_NE(text.find(" | sfm: pose graph (at 0s)", ticks), std::string::npos)
      << text;
  EXPECT_EQ(text.find("1/10"), std::string::npos);
}

TEST(ProgressTest, RunDrawsOnStderrOnlyWhenAsked) {
  Harness h;
  RunOptions options;
  options.threads = 2;
  std::vector<std::pair<int64_t, int64_t>> calls;
  options.on_tick = [&](int64_t done, int64_t expected) {
    calls.emplace_back(done, expected);
  };
  ::testing::internal::CaptureStderr();
  ASSERT_TRUE(h.Run(kGraph, options).ok()) << h.report.status;
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  ASSERT_EQ(calls.size(), 25u);
  for (size_t i = 0; i < calls.size(); ++i) {
    EXPECT_EQ(calls[i].first, static_cast<int64_t>(i + 1));
    EXPECT_EQ(calls[i].second, 25);  // the source's SetExpectedTicks
  }
  options.on_tick = nullptr;
  options.progress = true;
  ::testing::internal::CaptureStderr();
  ASSERT_TRUE(h.Run(kGraph, options).ok()) << h.report.status;
  std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err.rfind("\r1/25 ticks", 0), 0u) << err;
  EXPECT_EQ(err.find(" | "), std::string::npos) << "no node set a status";
  ASSERT_GE(err.size(), 4u);
  EXPECT_EQ(err.substr(err.size() - 4), "\r\033[K")
      << "line cleared at the end";
}

}  // namespace
}  // namespace rir::sched_test
