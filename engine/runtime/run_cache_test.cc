// The run cache: keys cover params and everything upstream, a rerun with
// reuse runs only what changed and what depends on it, a reused value is
// the computed one, a corrupt entry is a warning and a recompute, and the
// entry format rejects truncated and altered bytes.

#include "engine/runtime/run_cache.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/runtime/byte_codec.h"
#include "engine/runtime/scheduler_test_nodes.h"
#include "engine/runtime/type_registry.h"

namespace rir::sched_test {
namespace {

namespace fs = std::filesystem;

// Cacheable collector: SUM = scale * the sum of IN.
class Total : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("cache_test/Total", "Sums a stream (cacheable).");
    c.Input(StreamPort<int64_t>("IN", "numbers").Collect());
    c.Output(SidePort<double>("SUM", "the sum"));
    c.params.Double("scale", 1.0, "factor");
    c.cacheable = true;
    return c;
  }
  Status Process(NodeContext& ctx) override {
    GetProbe().Event("process:" + ctx.node_name());
    double sum = 0;
    for (const Packet& p : ctx.Collected("IN")) {
      sum += static_cast<double>(*p.Get<int64_t>().value());
    }
    return ctx.Emit<double>("SUM", sum * ctx.params().GetDouble("scale"));
  }
};

// Cacheable side node: OUT = A / divisor (a value with many digits).
class Divide : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("cache_test/Divide", "Divides (cacheable).");
    c.Input(SidePort<double>("A", "dividend"));
    c.Output(SidePort<double>("OUT", "quotient"));
    c.params.Double("divisor", 3.0, "divisor");
    c.cacheable = true;
    return c;
  }
  Status Process(NodeContext& ctx) override {
    GetProbe().Event("process:" + ctx.node_name());
    RIR_ASSIGN_OR_RETURN(const double* a, ctx.Input<double>("A"));
    return ctx.Emit<double>("OUT", *a / ctx.params().GetDouble("divisor"));
  }
};

// Sink: records the bits of its side input.
class Record : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("cache_test/Record", "Records a value.");
    c.Input(SidePort<double>("VALUE", "value"));
    return c;
  }
  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const double* v, ctx.Input<double>("VALUE"));
    std::ostringstream os;
    os.precision(17);
    os << "record:" << ctx.node_name() << "=" << *v;
    GetProbe().Event(os.str());
    return Status::Ok();
  }
};

NodeRegistry& CacheRegistry() {
  static NodeRegistry* registry = [] {
    auto* r = new NodeRegistry();
    for (Status s : {r->Register<Count>(), r->Register<Total>(),
                     r->Register<Divide>(), r->Register<Record>()}) {
      if (!s.ok()) ADD_FAILURE() << s;
    }
    return r;
  }();
  return *registry;
}

std::string Graph(int count, double divisor) {
  return "graph: cached\nnodes:\n"
         "  - {name: src, type: test/Count, outputs: {OUT: raw}, params: "
         "{count: " +
         std::to_string(count) +
         "}}\n"
         "  - {name: total, type: cache_test/Total, inputs: {IN: raw}, "
         "outputs: {SUM: sum}}\n"
         "  - {name: late, type: cache_test/Divide, inputs: {A: sum}, "
         "outputs: {OUT: late}, params: {divisor: " +
         std::to_string(divisor) +
         "}}\n"
         "  - {name: sink, type: cache_test/Record, inputs: {VALUE: late}}\n";
}

struct CacheRun {
  GraphConfig config;
  ValidatedGraph graph;
  RunReport report;
  std::vector<std::string> events;

  Status Run(const std::string& yaml, const std::string& dir, bool reuse) {
    GetProbe().Reset();
    Diagnostics diags;
    config = ParseGraphString(yaml, "test.yaml", &diags);
    if (diags.empty()) graph = ValidateGraph(config, CacheRegistry(), &diags);
    if (!diags.empty()) return diags.ToStatus();
    RunOptions options;
    options.threads = 2;
    options.cache.dir = dir;
    options.cache.reuse = reuse;
    Status status = RunGraph(graph, options, &report);
    events = GetProbe().events;
    return status;
  }
  std::string Decision(const std::string& node) const {
    for (const NodeStats& s : report.nodes) {
      if (s.name == node) return s.cache;
    }
    return "?";
  }
  std::string Key(const std::string& node) const {
    for (const NodeStats& s : report.nodes) {
      if (s.name == node) return s.cache_key;
    }
    return "";
  }
  bool Saw(const std::string& event) const {
    return std::find(events.begin(), events.end(), event) != events.end();
  }
  std::string Recorded() const {
    for (const std::string& e : events) {
      if (e.rfind("record:", 0) == 0) return e;
    }
    return "";
  }
};

class RunCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() /
            ("rir_run_cache_test_" + std::to_string(::getpid())))
               .string();
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

TEST_F(RunCacheTest, RerunReusesAndSkipsWhatNothingNeeds) {
  CacheRun first;
  ASSERT_TRUE(first.Run(Graph(50, 3.0), dir_, /*reuse=*/false).ok());
  EXPECT_EQ(first.Decision("src"), "computed");
  EXPECT_EQ(first.Decision("total"), "computed");
  EXPECT_EQ(first.Decision("late"), "computed");
  EXPECT_TRUE(fs::exists(dir_ + "/" + first.Key("total") + ".rirc"));
  EXPECT_TRUE(fs::exists(dir_ + "/" + first.Key("late") + ".rirc"));
  // 1225 / 3: a double whose decimal text would lose bits at %.6g.
  EXPECT_EQ(first.Recorded(), "record:sink=408.33333333333331");

  CacheRun second;
  ASSERT_TRUE(second.Run(Graph(50, 3.0), dir_, /*reuse=*/true).ok());
  EXPECT_EQ(second.Decision("late"), "reused");
  EXPECT_EQ(second.Decision("total"), "skipped");  // only late needed it
  EXPECT_EQ(second.Decision("src"), "skipped");
  EXPECT_EQ(second.Decision("sink"), "computed");
  EXPECT_FALSE(second.Saw("open:src"));
  EXPECT_FALSE(second.Saw("process:total"));
  EXPECT_FALSE(second.Saw("process:late"));
  EXPECT_EQ(second.report.ticks, 0);
  EXPECT_EQ(second.Recorded(), first.Recorded());
  EXPECT_EQ(second.Key("late"), first.Key("late"));
}

TEST_F(RunCacheTest, ChangingALateParamRerunsOnlyWhatDependsOnIt) {
  CacheRun first;
  ASSERT_TRUE(first.Run(Graph(50, 3.0), dir_, false).ok());
  CacheRun changed;
  ASSERT_TRUE(changed.Run(Graph(50, 7.0), dir_, true).ok());
  EXPECT_EQ(changed.Decision("late"), "computed");
  EXPECT_EQ(changed.Decision("total"), "reused");
  EXPECT_EQ(changed.Decision("src"), "skipped");
  EXPECT_NE(changed.Key("late"), first.Key("late"));
  EXPECT_EQ(changed.Key("total"), first.Key("total"));
  EXPECT_TRUE(changed.Saw("process:late"));
  EXPECT_FALSE(changed.Saw("process:total"));
  EXPECT_EQ(changed.Recorded(), "record:sink=175");

  // An upstream param changes every key below it.
  CacheRun upstream;
  ASSERT_TRUE(upstream.Run(Graph(40, 7.0), dir_, true).ok());
  EXPECT_EQ(upstream.Decision("src"), "computed");
  EXPECT_EQ(upstream.Decision("total"), "computed");
  EXPECT_EQ(upstream.Decision("late"), "computed");
  EXPECT_NE(upstream.Key("total"), first.Key("total"));
  EXPECT_EQ(upstream.Recorded(), "record:sink=111.42857142857143");
}

TEST_F(RunCacheTest, CorruptEntryIsAWarningAndARecompute) {
  CacheRun first;
  ASSERT_TRUE(first.Run(Graph(50, 3.0), dir_, false).ok());
  const std::string entry = dir_ + "/" + first.Key("late") + ".rirc";
  std::string bytes;
  {
    std::ifstream in(entry, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    bytes = os.str();
  }
  bytes[bytes.size() - 3] ^= 0x40;  // inside the stored double
  {
    std::ofstream out(entry, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  CacheRun second;
  ASSERT_TRUE(second.Run(Graph(50, 3.0), dir_, true).ok());
  EXPECT_EQ(second.Decision("late"), "computed");
  EXPECT_EQ(second.Decision("total"), "reused");  // late needs it again
  const NodeStats* late = nullptr;
  for (const NodeStats& s : second.report.nodes) {
    if (s.name == "late") late = &s;
  }
  ASSERT_NE(late, nullptr);
  EXPECT_NE(late->cache_note.find("checksum mismatch"), std::string::npos)
      << late->cache_note;
  EXPECT_EQ(second.Recorded(), first.Recorded());
  // The recompute stored a good entry again.
  CacheRun third;
  ASSERT_TRUE(third.Run(Graph(50, 3.0), dir_, true).ok());
  EXPECT_EQ(third.Decision("late"), "reused");
}

TEST_F(RunCacheTest, WithoutReuseEveryNodeRuns) {
  CacheRun first;
  ASSERT_TRUE(first.Run(Graph(20, 3.0), dir_, false).ok());
  CacheRun again;
  ASSERT_TRUE(again.Run(Graph(20, 3.0), dir_, false).ok());
  EXPECT_TRUE(again.Saw("process:total"));
  EXPECT_TRUE(again.Saw("process:late"));
  EXPECT_EQ(again.report.ticks, 20);
  CacheRun none;
  ASSERT_TRUE(none.Run(Graph(20, 3.0), "", true).ok());
  EXPECT_EQ(none.Decision("late"), "");  // no cache: no decision
  EXPECT_TRUE(none.Saw("process:late"));
}

TEST(CacheEntryTest, RoundTripsAndRejectsDamage) {
  CacheEntry entry;
  entry.key = "k";
  entry.node_type = "a/B";
  entry.node_name = "b";
  entry.values.push_back({"OUT", "std.double", 0.25, std::string("\0\1", 2)});
  entry.files.push_back({"top_view_path", true, "png bytes"});
  const std::string bytes = EncodeCacheEntry(entry);
  StatusOr<CacheEntry> back = DecodeCacheEntry(bytes, "x.rirc");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->values[0].bytes, entry.values[0].bytes);
  EXPECT_EQ(back->values[0].timestamp_s, 0.25);
  EXPECT_EQ(back->files[0].bytes, "png bytes");
  for (size_t cut : {size_t{0}, size_t{7}, size_t{20}, bytes.size() - 1}) {
    StatusOr<CacheEntry> bad =
        DecodeCacheEntry(std::string_view(bytes).substr(0, cut), "x.rirc");
    EXPECT_FALSE(bad.ok()) << cut;
  }
  std::string altered = bytes;
  altered.back() ^= 1;
  StatusOr<CacheEntry> bad = DecodeCacheEntry(altered, "x.rirc");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("x.rirc"), std::string::npos);
}

TEST(ByteCodecTest, StandardTypesRoundTripExactly) {
  const TypeRegistry& types = TypeRegistry::Global();
  const double third = 1.0 / 3.0;
  StatusOr<std::string> bytes = types.Encode(Packet::Make<double>(third));
  ASSERT_TRUE(bytes.ok());
  StatusOr<Packet> back = types.Decode(TypeKey<double>(), *bytes);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back->Get<double>().value(), third);
  std::vector<std::string> strings = {"a", "", "ünï"};
  bytes = types.Encode(Packet::Make<std::vector<std::string>>(strings));
  ASSERT_TRUE(bytes.ok());
  back = types.Decode(TypeKey<std::vector<std::string>>(), *bytes);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back->Get<std::vector<std::string>>().value(), strings);
  // Short or long bytes are refused, not read past the end.
  EXPECT_FALSE(types.Decode(TypeKey<double>(), bytes->substr(0, 3)).ok());
  EXPECT_FALSE(types.Decode(TypeKey<double>(), *bytes + "x").ok());
  ByteReader r(std::string_view("\xff\xff\xff\xff\xff\xff\xff\x7f", 8));
  EXPECT_EQ(r.Count(1), 0u);  // a huge count fails instead of allocating
  EXPECT_FALSE(r.ok());
}

TEST(PathFingerprintTest, ChangesWhenAFileChanges) {
  const fs::path dir = fs::temp_directory_path() /
                       ("rir_fingerprint_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "sub");
  { std::ofstream(dir / "sub" / "a.txt") << "one"; }
  const std::string before = PathFingerprint(dir.string());
  EXPECT_EQ(before, PathFingerprint(dir.string()));
  { std::ofstream(dir / "sub" / "a.txt") << "three"; }
  EXPECT_NE(before, PathFingerprint(dir.string()));
  EXPECT_EQ(PathFingerprint((dir / "none").string()), "missing\n");
  fs::remove_all(dir);
}

TEST(RemoveDeadTempFilesTest, RemovesOnlyTempFilesOfDeadProcesses) {
  const fs::path dir = fs::temp_directory_path() /
                       ("rir_dead_temp_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "labels" / "cam0");
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);  // `child` is now a pid that does not run
  const std::string dead = ".tmp." + std::to_string(child) + ".3";
  const std::string alive = ".tmp." + std::to_string(::getpid()) + ".0";
  for (const fs::path& f :
       {dir / "labels" / "cam0" / ("000003.png" + dead),
        dir / "labels" / "cam0" / ("000004.png" + alive),
        dir / "labels" / "cam0" / "000005.png", dir / ("place.yaml" + dead),
        dir / "notes.tmp.txt"}) {
    std::ofstream(f) << "x";
  }
  EXPECT_EQ(RemoveDeadTempFiles((dir / "place.yaml").string(), false), 1);
  EXPECT_EQ(RemoveDeadTempFiles(dir.string(), true), 1);
  EXPECT_FALSE(fs::exists(dir / "labels" / "cam0" / ("000003.png" + dead)));
  EXPECT_TRUE(fs::exists(dir / "labels" / "cam0" / ("000004.png" + alive)));
  EXPECT_TRUE(fs::exists(dir / "labels" / "cam0" / "000005.png"));
  EXPECT_TRUE(fs::exists(dir / "notes.tmp.txt"));
  EXPECT_EQ(RemoveDeadTempFiles((dir / "none").string(), true), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rir::sched_test
