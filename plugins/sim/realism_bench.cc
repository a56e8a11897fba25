// Realism of the simulator against real Kinect-class frames: prints a table
// sim vs real with the ratio and PASS/FAIL per figure (plugins/sim/README.md
// "Sensor model" has the numbers and what they mean).
//
//   sim_realism_bench [--data DIR] [--place kitchen] [--phase train]
//                     [--variant NAME (a test_variants entry)]
//                     [--stride 10] [--seed 1] [--threads 2] [--no-noise]
//                     [--sim-dir RIG_SEQUENCE]
//
// Real: 7-Scenes redkitchen (Kinect v1) and the SUN3D fragment, all frames,
// from DIR (default $RIR_DATA_DIR, else <source>/../shared/data/real): SIFT
// on the colour images, the depth figures on the depth images as recorded
// (in the depth camera, before registration to colour).
// Sim: the place's frames at 640x480 rendered on the fly (every stride-th
// frame, all four cameras), or a rig sequence written by `rir sim`.
// Figures (medians over images / patches, see realism.h):
//   SIFT keypoints per image       PASS when sim/real in [0.5, 2]
//   invalid depth pixels, %        PASS when |sim - real| <= 10 points
//   planar-patch residual per bin  PASS when sim/real in [0.5, 2]; bins
//                                  with < 30 patches on a side are n/a.
// Exit code: 0 all PASS, 1 a FAIL, 2 bad arguments or unreadable data.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>

#include "engine/vision/io/dataset.h"
#include "plugins/sim/realism.h"
#include "plugins/sim/simulator.h"

namespace rir::sim {
namespace {

constexpr size_t kMinPatches = 30;

struct Args {
  std::string data, place = "kitchen", phase = "train", variant, sim_dir;
  int stride = 10, threads = 2;
  uint32_t seed = 1;
  bool noise = true;
};

// A dataset's frames as its reader serves them (colour and depth in the
// colour camera).
Status AddDataset(const std::string& path, RealismStats* stats) {
  RIR_ASSIGN_OR_RETURN(auto reader, OpenDataset(path, {}));
  for (int64_t i = 0; i < reader->num_frames(); ++i) {
    RIR_ASSIGN_OR_RETURN(const RigFrame f, reader->ReadFrame(i));
    for (const RgbdImage& img : f.images) {
      RIR_RETURN_IF_ERROR(stats->Add(reader->rig().cameras[img.camera_index],
                                     img.color, img.depth,
                                     path + " frame " + std::to_string(i)));
    }
  }
  return Status::Ok();
}

// A real frame folder: SIFT on the colour the reader serves, depth figures
// on the depth images as the sensor recorded them (AddSensorDepth: the
// simulator models the sensor, not the registration to the colour camera).
Status AddRealFolder(const std::string& path, RealismStats* stats) {
  RIR_ASSIGN_OR_RETURN(auto reader, OpenDataset(path, {}));
  for (int64_t i = 0; i < reader->num_frames(); ++i) {
    RIR_ASSIGN_OR_RETURN(const RigFrame f, reader->ReadFrame(i));
    for (const RgbdImage& img : f.images) {
      RIR_RETURN_IF_ERROR(
          stats->AddColor(reader->rig().cameras[img.camera_index], img.color,
                          path + " frame " + std::to_string(i)));
    }
  }
  return AddSensorDepth(path, stats);
}

Status AddSimulation(const Args& a, RealismStats* stats) {
  RIR_ASSIGN_OR_RETURN(const std::string path, ResolvePlacePath(a.place));
  RIR_ASSIGN_OR_RETURN(const Place place, LoadPlace(path, a.variant));
  SimOptions opt;
  opt.phase = a.phase == "test" ? Phase::kTest : Phase::kTrain;
  opt.seed = a.seed;
  opt.stride = a.stride;
  opt.threads = a.threads;
  if (!a.noise) opt.sensor = SensorOptions::Ideal();
  RIR_ASSIGN_OR_RETURN(auto sim, Simulator::Create(place, opt));
  for (int64_t t = 0; t < sim->NumFrames(); ++t) {
    RIR_ASSIGN_OR_RETURN(const RigFrame f, sim->RenderFrame(t));
    for (const RgbdImage& img : f.images) {
      RIR_RETURN_IF_ERROR(stats->Add(sim->true_rig().cameras[img.camera_index],
                                     img.color, img.depth,
                                     a.place + " frame " + std::to_string(t)));
    }
  }
  return Status::Ok();
}

// One table row; returns false for a FAIL.
bool Row(const std::string& figure, double k7, double sun, double real,
         double sim, bool difference, double lo, double hi,
         const std::string& goal, bool na = false) {
  const double cmp = difference ? sim - real : sim / real;
  const bool pass = !na && cmp >= lo && cmp <= hi;
  std::printf("%-30s %9.2f %9.2f %9.2f %9.2f %9.2f%s  %-12s %s\n",
              figure.c_str(), k7, sun, real, sim, cmp,
              difference ? " pt" : " x ", goal.c_str(),
              na     ? "n/a"
              : pass ? "PASS"
                     : "FAIL");
  return na || pass;
}

int Run(const Args& a) {
  const RealismOptions ropt;
  RealismStats k7(ropt), sun(ropt), sim(ropt);
  for (auto [dir, stats] :
       {std::pair{a.data + "/7scenes-redkitchen-a", &k7},
        std::pair{a.data + "/sun3d-office-3dmatch/fragment-1", &sun}}) {
    const Status s = AddRealFolder(dir, stats);
    if (!s.ok()) {
      std::cerr << "sim_realism_bench: " << s << "\n";
      return 2;
    }
  }
  RealismStats real(ropt);
  real.Merge(k7);
  real.Merge(sun);
  Status s = Status::Ok();
  if (a.sim_dir.empty()) {
    s = AddSimulation(a, &sim);
  } else {
    s = AddDataset(a.sim_dir, &sim);
  }
  if (!s.ok()) {
    std::cerr << "sim_realism_bench: " << s << "\n";
    return 2;
  }
  std::printf("images: 7-Scenes %lld, SUN3D %lld, sim %lld (%s)\n",
              static_cast<long long>(k7.num_images()),
              static_cast<long long>(sun.num_images()),
              static_cast<long long>(sim.num_images()),
              a.sim_dir.empty()
                  ? (a.place + " " + a.phase + " stride " +
                     std::to_string(a.stride) + (a.noise ? "" : " no noise"))
                        .c_str()
                  : a.sim_dir.c_str());
  std::printf("%-30s %9s %9s %9s %9s %11s  %-12s %s\n", "figure (median)",
              "7-Scenes", "SUN3D", "real", "sim", "sim vs real", "goal",
              "result");
  bool ok = true;
  ok &= Row("SIFT keypoints / image", Median(k7.sift_counts()),
            Median(sun.sift_counts()), Median(real.sift_counts()),
            Median(sim.sift_counts()), false, 0.5, 2.0, "0.5-2x");
  ok &= Row("invalid depth, %", 100 * Median(k7.invalid_fractions()),
            100 * Median(sun.invalid_fractions()),
            100 * Median(real.invalid_fractions()),
            100 * Median(sim.invalid_fractions()), true, -10, 10, "+-10 pt");
  const auto& edges = ropt.bin_edges_m;
  for (size_t b = 0; b < real.num_bins(); ++b) {
    char label[64];
    std::snprintf(label, sizeof(label), "plane resid. mm %.1f-%.1f m", edges[b],
                  edges[b + 1]);
    const bool na = real.bin_residuals(b).size() < kMinPatches ||
                    sim.bin_residuals(b).size() < kMinPatches;
    ok &= Row(
        label, 1e3 * Median(k7.bin_residuals(b)),
        1e3 * Median(sun.bin_residuals(b)), 1e3 * Median(real.bin_residuals(b)),
        1e3 * Median(sim.bin_residuals(b)), false, 0.5, 2.0, "0.5-2x", na);
    std::printf("%-30s %9zu %9zu %9zu %9zu\n", "  patches",
                k7.bin_residuals(b).size(), sun.bin_residuals(b).size(),
                real.bin_residuals(b).size(), sim.bin_residuals(b).size());
  }
  std::printf("overall: %s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace rir::sim

namespace {
// True when `text` is a whole decimal integer >= lo (and fits an int).
bool IntAtLeast(const std::string& text, long lo) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  return end != text.c_str() && *end == 0 && v >= lo && v <= 1000000000L;
}
}  // namespace

int main(int argc, char** argv) {
  rir::sim::Args a;
  if (const char* env = std::getenv("RIR_DATA_DIR")) {
    a.data = env;
  } else {
    a.data = std::string(RIR_SOURCE_DIR) + "/../shared/data/real";
  }
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    if (f == "--help" || f == "-h") {
      std::cout << "usage: sim_realism_bench [--data DIR] [--place P] [--phase "
                   "train|test] [--variant NAME]\n"
                   "  [--stride K] [--seed N] [--threads N] [--no-noise] "
                   "[--sim-dir SEQ]\n"
                   "Prints SIFT, invalid-depth and planar-residual figures, "
                   "sim vs real.\n";
      return 0;
    }
    if (f == "--no-noise") {
      a.noise = false;
      continue;
    }
    if (i + 1 >= argc) {
      std::cerr << "sim_realism_bench: unknown or incomplete option " << f
                << "\n";
      return 2;
    }
    const std::string v = argv[++i];
    if (f == "--data") {
      a.data = v;
    } else if (f == "--place") {
      a.place = v;
    } else if (f == "--variant") {
      a.variant = v;
    } else if (f == "--phase" && (v == "train" || v == "test")) {
      a.phase = v;
    } else if (f == "--sim-dir") {
      a.sim_dir = v;
    } else if ((f == "--stride" || f == "--threads" || f == "--seed") &&
               IntAtLeast(v, f == "--seed" ? 0 : 1)) {
      const int n = std::atoi(v.c_str());
      if (f == "--stride") a.stride = n;
      if (f == "--threads") a.threads = n;
      if (f == "--seed") a.seed = static_cast<uint32_t>(n);
    } else {
      std::cerr << "sim_realism_bench: bad option " << f << " " << v << "\n";
      return 2;
    }
  }
  return rir::sim::Run(a);
}
