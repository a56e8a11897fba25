// Server cost per request, in-process over loopback: a validated, atomic
// save of a LabelMe document with N polygons, and the task list (which
// reads every annotation file) of a bundle.
//   annotate_server_bench --benchmark_min_time=2s

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/annotator/annotator_test_data.h"
#include "tools/annotate_server.h"

// Last: <httplib.h> brings in <resolv.h>, whose `_res` macro breaks Eigen.
#include <httplib.h>

namespace rir::annotate {
namespace {

namespace fs = std::filesystem;

struct Fixture {
  fs::path root;
  std::unique_ptr<AnnotateServer> server;
  std::thread thread;
  explicit Fixture(int frames) {
    root = fs::temp_directory_path() /
           ("rir_server_bench_" + std::to_string(::getpid()));
    fs::remove_all(root);
    testing::SyntheticSequence seq;
    seq.frames = frames;
    (void)testing::WriteSyntheticSequence((root / "seq").string(), seq);
    ExportOptions ex;
    ex.place = (root / "seq").string();
    ex.out = (root / "bundle").string();
    ex.stride = 1;
    (void)ExportBundle(ex);
    ServeOptions opt;
    opt.port = 0;
    server = std::move(AnnotateServer::Create(ex.out, opt).value());
    (void)server->Bind();
    thread = std::thread([this] { (void)server->Run(); });
  }
  ~Fixture() {
    server->Stop();
    thread.join();
    fs::remove_all(root);
  }
};

std::string Doc(int polygons, int vertices) {
  nlohmann::json shapes = nlohmann::json::array();
  for (int i = 0; i < polygons; ++i) {
    nlohmann::json pts = nlohmann::json::array();
    for (int k = 0; k < vertices; ++k) {
      const double a = 6.2831853 * k / vertices;
      pts.push_back({160 + 50 * std::cos(a), 120 + 50 * std::sin(a)});
    }
    shapes.push_back({{"label", "box"},
                      {"points", pts},
                      {"group_id", i + 1},
                      {"shape_type", "polygon"}});
  }
  return nlohmann::json{{"version", "5.2.1"},
                        {"shapes", shapes},
                        {"imagePath", "cam0_000000.png"},
                        {"imageData", nullptr},
                        {"imageHeight", 240},
                        {"imageWidth", 320}}
      .dump();
}

void BM_Save(benchmark::State& state) {
  Fixture f(1);
  httplib::Client c("127.0.0.1", f.server->port());
  c.set_default_headers({{"X-Rir-Token", f.server->token()}});
  const std::string body = Doc(static_cast<int>(state.range(0)), 24);
  for (auto _ : state) {
    auto r = c.Put("/api/annotation/cam0_000000", body, "application/json");
    if (!r || r->status != 200) state.SkipWithError("save failed");
  }
  state.counters["body_kib"] = body.size() / 1024.0;
}
BENCHMARK(BM_Save)->Arg(1)->Arg(20)->Arg(200)->Unit(benchmark::kMillisecond);

void BM_TaskList(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));  // 2 cameras per frame
  httplib::Client c("127.0.0.1", f.server->port());
  for (auto _ : state) {
    auto r = c.Get("/api/tasks");
    if (!r || r->status != 200) state.SkipWithError("task list failed");
  }
  state.counters["tasks"] = 2.0 * state.range(0);
}
BENCHMARK(BM_TaskList)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rir::annotate

BENCHMARK_MAIN();
