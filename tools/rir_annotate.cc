// rir annotate export PLACE [--out DIR] [--frames cam:tick,...] [--stride K]
//                          [--categories FILE|a,b,c] [--overwrite]
// rir annotate serve BUNDLE_OR_PLACE [--port N] [--host H] [--max-body-mb M]
//                                   [--allow-host NAME]...
// The human annotation tool (docs/annotator.md).

#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <thread>

#include "tools/annotate_bundle.h"
#include "tools/annotate_server.h"
#include "tools/cli_util.h"
#include "tools/commands.h"

namespace rir::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: rir annotate export PLACE [--out DIR] [--frames cam:tick,...]\n"
    "                           [--stride K] [--categories FILE|a,b,c] "
    "[--overwrite]\n"
    "       rir annotate serve BUNDLE_OR_PLACE [--port N] [--host H]\n"
    "                           [--max-body-mb M] [--allow-host NAME]...\n\n"
    "export writes a task bundle (images, tasks.json, empty LabelMe JSON,\n"
    "categories.txt); serve runs the browser annotator on it (a PLACE is\n"
    "exported to PLACE/annotation_bundle first). See docs/annotator.md.\n";

bool ParseLong(const std::string& text, long lo, long hi, long* out) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != 0 || v < lo || v > hi) return false;
  *out = v;
  return true;
}

int Export(int argc, char** argv) {
  annotate::ExportOptions opt;
  std::string stride;
  bool overwrite = false;
  std::vector<std::string> pos;
  ArgParser p("annotate export", "annotate export PLACE [options]",
              "Writes a self-contained annotation task bundle of PLACE (a "
              "dataset folder or a place directory).");
  p.Positionals("PLACE", 1, 1, &pos, "dataset folder or place directory");
  p.Option("out", "DIR", &opt.out,
           "bundle folder (default PLACE/annotation_bundle)");
  p.Option("frames", "CAM:TICK,...", &opt.frames, "these images only");
  p.Option("stride", "K", &stride, "every K-th tick, all cameras");
  p.Option("categories", "FILE|a,b,c", &opt.categories,
           "category list (default PLACE/categories.txt, else the place's "
           "instances.yaml)");
  p.Flag("overwrite", &overwrite,
         "refresh an existing bundle (annotations are kept)");
  p.Epilog(
      "Tasks, first match wins: --frames, --stride, PLACE/selected_views.txt\n"
      "(or .yaml, written by view selection), else every 10th tick.\n");
  if (auto code = p.Parse(argc, argv)) return *code;
  opt.place = pos[0];
  opt.overwrite = overwrite;
  if (!stride.empty()) {
    long k = 0;
    if (!ParseLong(stride, 1, 1000000000, &k)) {
      std::cerr << "rir annotate export: --stride '" << stride
                << "' must be an integer >= 1\n";
      return kExitUsage;
    }
    opt.stride = k;
  }
  if (!opt.frames.empty()) {
    // Checked here so that a mistyped option is a usage error (exit 2).
    const auto views = annotate::ParseFramesOption(opt.frames);
    if (!views.ok()) {
      std::cerr << "rir annotate export: " << views.status() << "\n";
      return kExitUsage;
    }
  }
  StatusOr<annotate::Bundle> b = annotate::ExportBundle(opt);
  if (!b.ok()) {
    std::cerr << "rir annotate export: " << b.status() << "\n";
    return kExitRunFailed;
  }
  std::cout << "wrote " << b->tasks.size() << " tasks (" << b->selection << ", "
            << b->categories.size() << " categories) to " << b->dir << "\n";
  return kExitOk;
}

int Serve(int argc, char** argv) {
  annotate::ServeOptions opt;
  std::string port = std::to_string(opt.port), max_mb = "4";
  std::vector<std::string> pos;
  ArgParser p("annotate serve", "annotate serve BUNDLE_OR_PLACE [options]",
              "Serves the browser annotator for a task bundle.");
  p.Positionals("BUNDLE_OR_PLACE", 1, 1, &pos,
                "bundle folder, or a place (exported first)");
  p.Option("port", "N", &port, "TCP port, 0 = any free one (default 8765)");
  p.Option("host", "H", &opt.host,
           "address to listen on (default 127.0.0.1: this machine only)");
  p.Option("max-body-mb", "M", &max_mb, "largest accepted save (default 4)");
  p.Repeated("allow-host", "NAME", &opt.allowed_hosts,
             "also answer to this host name or address (no port), e.g. the "
             "machine's name with --host 0.0.0.0");
  if (auto code = p.Parse(argc, argv)) return *code;
  for (const std::string& name : opt.allowed_hosts) {
    // One colon is "name:port"; IPv6 addresses have more.
    if (name.empty() || name.find_first_of("/@ \t") != std::string::npos ||
        std::count(name.begin(), name.end(), ':') == 1) {
      std::cerr << "rir annotate serve: --allow-host '" << name
                << "' must be a host name or IP address without port\n";
      return kExitUsage;
    }
  }
  long port_n = 0, mb = 0;
  if (!ParseLong(port, 0, 65535, &port_n) || !ParseLong(max_mb, 1, 1024, &mb)) {
    std::cerr << "rir annotate serve: --port must be 0..65535 and "
                 "--max-body-mb 1..1024\n";
    return kExitUsage;
  }
  opt.port = static_cast<int>(port_n);
  opt.max_body_bytes = static_cast<size_t>(mb) << 20;

  std::string dir = pos[0];
  if (!fs::exists(dir + "/tasks.json")) {
    annotate::ExportOptions ex;
    ex.place = dir;
    ex.out = dir + "/annotation_bundle";
    if (!fs::exists(ex.out + "/tasks.json")) {
      StatusOr<annotate::Bundle> b = annotate::ExportBundle(ex);
      if (!b.ok()) {
        std::cerr << "rir annotate serve: " << b.status() << "\n";
        return kExitRunFailed;
      }
      std::cerr << "exported " << b->tasks.size() << " tasks to " << b->dir
                << "\n";
    }
    dir = ex.out;
  }
  auto server = annotate::AnnotateServer::Create(dir, opt);
  if (!server.ok()) {
    std::cerr << "rir annotate serve: " << server.status() << "\n";
    return kExitRunFailed;
  }
  if (Status s = (*server)->Bind(); !s.ok()) {
    std::cerr << "rir annotate serve: " << s << "\n";
    return kExitRunFailed;
  }
  // Ctrl+C / SIGTERM stop the server cleanly: the signals are blocked here
  // (and so in every thread started below) and taken by one waiting thread,
  // so no HTTP thread is interrupted half-way through writing a file.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);
  annotate::AnnotateServer* srv = server->get();
  std::thread waiter([sigs, srv] {
    int sig = 0;
    sigwait(&sigs, &sig);
    srv->Stop();
  });
  std::cout << "serving " << srv->bundle().tasks.size() << " tasks of "
            << srv->bundle().dir << " at http://" << opt.host << ":"
            << srv->port() << "/ (Ctrl+C to stop)" << std::endl;
  const Status run = srv->Run();
  // Wake the waiter if the server ended on its own.
  pthread_kill(waiter.native_handle(), SIGTERM);
  waiter.join();
  if (!run.ok()) {
    std::cerr << "rir annotate serve: " << run << "\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace

int CmdAnnotate(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" ||
      std::string(argv[1]) == "-h") {
    (argc < 2 ? std::cerr : std::cout) << kUsage;
    return argc < 2 ? kExitUsage : kExitOk;
  }
  const std::string sub = argv[1];
  if (sub == "export") return Export(argc - 1, argv + 1);
  if (sub == "serve") return Serve(argc - 1, argv + 1);
  std::cerr << "rir annotate: unknown subcommand '" << sub
            << "' (export or serve)\n"
            << kUsage;
  return kExitUsage;
}

}  // namespace rir::cli
