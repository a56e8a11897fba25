// rir sim PLACE --phase train|test --out DIR [--seed N] [--stride K]
//               [--variant NAME] [--resolution WxH] [--threads N]
//               [--no-noise] [--overwrite]
// Renders a simulated place's scan into a rig sequence (design §5) with
// ground truth, the place's mesh and a top view (plugins/sim/README.md).
// With --shares (test phase) it prints the labelled test pixels by kind
// instead (plugins/sim/test_shares.h).

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>

#include "plugins/sim/sim_output.h"
#include "plugins/sim/simulator.h"
#include "plugins/sim/test_shares.h"
#include "tools/commands.h"

namespace rir::cli {
namespace {

constexpr const char* kUsage =
    "usage: rir sim PLACE --phase train|test --out DIR [--seed N] [--stride K]\n"
    "               [--variant NAME] [--resolution WxH] [--threads N]\n"
    "               [--no-noise] [--overwrite]\n"
    "       rir sim PLACE --phase test --shares [--max-color-diff D] [...]\n"
    "  PLACE         built-in place (demo, kitchen, office, tea_area,\n"
    "                meeting_place) or a place file (docs/places.md)\n"
    "  --phase       train (rotate-and-move scan) or test (changed place)\n"
    "  --variant     test phase: the place file's test_variants entry NAME\n"
    "                (e.g. mild) instead of its test_changes\n"
    "  --out DIR     output rig sequence folder\n"
    "  --seed N      rig perturbation and sensor noise seed (default 1)\n"
    "  --stride K    keep every K-th frame of the path (default 1)\n"
    "  --resolution  image size, default 640x480\n"
    "  --threads N   frames rendered in parallel (default: cores)\n"
    "  --no-noise    ideal sensor (exact depth, no colour noise)\n"
    "  --overwrite   replace a folder that holds a sequence (once the new\n"
    "                one is complete; a failure leaves DIR as it was)\n"
    "  --shares      instead of writing: print the labelled test pixels by\n"
    "                kind (static unmovable/movable, moved, new, relit),\n"
    "                percent, as a Markdown row (plugins/sim/test_shares.h)\n"
    "  --max-color-diff D  relit: colour differs from the same view under\n"
    "                the training light by more than D (mean abs BGR, 40)\n";

bool ParseDouble(const std::string& text, double lo, double hi, double* out) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != 0 || !std::isfinite(v) || v < lo ||
      v > hi) {
    return false;
  }
  *out = v;
  return true;
}

bool ParseInt(const std::string& text, long lo, long hi, long* out) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != 0 || v < lo || v > hi) return false;
  *out = v;
  return true;
}

}  // namespace

int CmdSim(int argc, char** argv) {
  std::string place_arg, phase, out, variant;
  long seed = 1, stride = 1;
  long threads = std::max(1u, std::thread::hardware_concurrency());
  bool noise = true, overwrite = false, shares = false;
  double max_color_diff = 40.0;
  sim::SimOptions opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* flag) -> const char* {
      if (i + 1 >= argc) {
        std::cerr << "rir sim: " << flag << " needs a value\n" << kUsage;
        return nullptr;
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--phase" || a == "--out" || a == "--seed" || a == "--stride" ||
               a == "--resolution" || a == "--threads" || a == "--variant" ||
               a == "--max-color-diff") {
      const char* v = value(a.c_str());
      if (v == nullptr) return 2;
      if (a == "--phase") phase = v;
      if (a == "--variant") variant = v;
      if (a == "--max-color-diff" &&
          !ParseDouble(v, 0.0, 255.0, &max_color_diff)) {
        std::cerr << "rir sim: --max-color-diff = '" << v
                  << "' is not a number in [0, 255]\n";
        return 2;
      }
      if (a == "--out") out = v;
      if ((a == "--seed" && !ParseInt(v, 0, 0xFFFFFFFFl, &seed)) ||
          (a == "--stride" && !ParseInt(v, 1, 1000000, &stride)) ||
          (a == "--threads" && !ParseInt(v, 1, 256, &threads))) {
        std::cerr << "rir sim: " << a << " = '" << v << "' is not a valid integer"
                  << (a == "--seed" ? " >= 0" : " >= 1") << "\n";
        return 2;
      }
      if (a == "--resolution") {
        const Status s = sim::ParseResolution(v, &opt.rig.width, &opt.rig.height);
        if (!s.ok()) {
          std::cerr << "rir sim: --resolution: " << s.message() << "\n";
          return 2;
        }
      }
    } else if (a == "--no-noise") {
      noise = false;
    } else if (a == "--overwrite") {
      overwrite = true;
    } else if (a == "--shares") {
      shares = true;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "rir sim: unknown option " << a << "\n" << kUsage;
      return 2;
    } else if (place_arg.empty()) {
      place_arg = a;
    } else {
      std::cerr << "rir sim: unexpected argument " << a << "\n" << kUsage;
      return 2;
    }
  }
  if (!phase.empty() && phase != "train" && phase != "test") {
    std::cerr << "rir sim: --phase " << phase
              << ": not a phase (train or test)\n";
    return 2;
  }
  if (shares && phase != "test") {
    std::cerr << "rir sim: --shares measures the test phase: give --phase "
                 "test\n";
    return 2;
  }
  if (place_arg.empty() || (out.empty() && !shares) || phase.empty()) {
    std::cerr << "rir sim: PLACE, --phase train|test and --out DIR are required\n"
              << kUsage;
    return 2;
  }
  auto path = sim::ResolvePlacePath(place_arg);
  if (!path.ok()) {
    std::cerr << "rir sim: " << path.status() << "\n";
    return 2;
  }
  auto place = sim::LoadPlace(path.value(), variant);
  if (!place.ok()) {
    std::cerr << "rir sim: " << place.status() << "\n";
    return 2;
  }
  opt.phase = phase == "test" ? sim::Phase::kTest : sim::Phase::kTrain;
  opt.seed = static_cast<uint32_t>(seed);
  opt.stride = static_cast<int>(stride);
  if (!noise) opt.sensor = sim::SensorOptions::Ideal();
  if (shares) {
    opt.threads = static_cast<int>(threads);
    auto measured = sim::MeasureTestShares(*place, opt, max_color_diff);
    if (!measured.ok()) {
      std::cerr << "rir sim: " << measured.status() << "\n";
      return 1;
    }
    std::cout << sim::SharesRow(
                     place->name + (variant.empty() ? "" : " (" + variant + ")"),
                     *measured)
              << "\n";
    return 0;
  }
  auto simulator = sim::Simulator::Create(place.value(), opt);
  if (!simulator.ok()) {
    std::cerr << "rir sim: " << simulator.status() << "\n";
    return 1;
  }
  const sim::Simulator& s = *simulator.value();
  std::cerr << "rir sim: " << place->name << " " << phase << ": "
            << s.NumFrames() << " rig frames x " << s.true_rig().cameras.size()
            << " cameras -> " << out << "\n";
  sim::OutputOptions oo;
  oo.overwrite = overwrite;
  oo.threads = static_cast<int>(threads);
  const bool tty = isatty(2);
  oo.progress = [tty](int64_t done, int64_t total) {
    if (tty && (done % 10 == 0 || done == total)) {
      std::fprintf(stderr, "\r  %lld / %lld frames", static_cast<long long>(done),
                   static_cast<long long>(total));
      if (done == total) std::fprintf(stderr, "\n");
    }
  };
  const Status st = sim::WriteSimulation(s, out, oo);
  if (!st.ok()) {
    std::cerr << "rir sim: " << st << "\n";
    return 1;
  }
  return 0;
}

}  // namespace rir::cli
