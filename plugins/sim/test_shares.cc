// The share of labelled test pixels by kind: what a test phase asks of a
// recogniser (docs/places.md, "Harder test phases").
//
//   sim_test_shares PLACE [--variant NAME] [--stride 10] [--resolution 320x240]
//                   [--threads 2] [--max-color-diff 40]
//
// Every stride-th test frame is rendered twice with the same sensor noise:
// under the test phase's light and under the training phase's light (the
// test geometry both times). Each pixel with valid depth and a label counts
// as one of: static unmovable, static movable (instances of status static),
// moved, new; a static pixel whose colour differs between the two renders
// by more than --max-color-diff (mean absolute BGR, the baselines' colour
// test) counts as relit instead. Prints a Markdown row per place with the
// shares in percent.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "plugins/sim/place.h"
#include "plugins/sim/rig_model.h"
#include "plugins/sim/simulator.h"

namespace rir::sim {
namespace {

// The place with the test phase's lighting changes undone.
Place TrainingLight(Place place) {
  TestChanges& t = place.test;
  t.light_changes.clear();
  t.lamps.clear();
  t.ambient.reset();
  t.daylight.reset();
  t.exposure_bias = 1.0;
  t.light_gain = 1.0;
  t.light_tint = Eigen::Vector3d::Ones();
  return place;
}

int Run(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help") {
    std::cerr << "usage: sim_test_shares PLACE [--variant NAME] [--stride K] "
                 "[--resolution WxH] [--threads N] [--max-color-diff D]\n";
    return 2;
  }
  std::string place_arg = argv[1], variant;
  SimOptions opt;
  opt.phase = Phase::kTest;
  opt.stride = 10;
  opt.threads = 2;
  opt.rig.width = 320;
  opt.rig.height = 240;
  double max_color_diff = 40;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--variant") {
      variant = v;
    } else if (a == "--stride") {
      opt.stride = std::atoi(v.c_str());
    } else if (a == "--threads") {
      opt.threads = std::atoi(v.c_str());
    } else if (a == "--max-color-diff") {
      max_color_diff = std::atof(v.c_str());
    } else if (a == "--resolution") {
      const Status s = ParseResolution(v, &opt.rig.width, &opt.rig.height);
      if (!s.ok()) {
        std::cerr << "sim_test_shares: --resolution: " << s << "\n";
        return 2;
      }
    } else {
      std::cerr << "sim_test_shares: unknown option " << a << "\n";
      return 2;
    }
  }
  StatusOr<std::string> path = ResolvePlacePath(place_arg);
  StatusOr<Place> place =
      path.ok() ? LoadPlace(*path, variant) : StatusOr<Place>(path.status());
  if (!place.ok()) {
    std::cerr << "sim_test_shares: " << place.status() << "\n";
    return 2;
  }
  auto test = Simulator::Create(*place, opt);
  auto relit = Simulator::Create(TrainingLight(*place), opt);
  if (!test.ok() || !relit.ok()) {
    std::cerr << "sim_test_shares: "
              << (test.ok() ? relit.status() : test.status()) << "\n";
    return 2;
  }
  const InstanceTable& table = (*test)->scene().instances;
  // 0 static unmovable, 1 static movable, 2 moved, 3 new, 4 relit.
  int64_t counts[5] = {0, 0, 0, 0, 0};
  for (int64_t t = 0; t < (*test)->NumFrames(); ++t) {
    StatusOr<RigFrame> a = (*test)->RenderFrame(t);
    StatusOr<RigFrame> b = (*relit)->RenderFrame(t);
    if (!a.ok() || !b.ok()) {
      std::cerr << "sim_test_shares: " << (a.ok() ? b.status() : a.status())
                << "\n";
      return 1;
    }
    for (size_t c = 0; c < a->images.size(); ++c) {
      const cv::Mat& depth = a->images[c].depth;
      const cv::Mat& ids = a->labels[c]->ids;
      const cv::Mat& ca = a->images[c].color;
      const cv::Mat& cb = b->images[c].color;
      for (int r = 0; r < depth.rows; ++r) {
        for (int u = 0; u < depth.cols; ++u) {
          const int32_t id = ids.at<int32_t>(r, u);
          if (depth.at<float>(r, u) <= 0 || id == 0) continue;
          const InstanceInfo* info = table.Find(id);
          if (info == nullptr) continue;
          int kind = info->status == "new" ? 3 : info->status == "moved" ? 2
                     : info->movable                                   ? 1
                                                                       : 0;
          if (kind <= 1) {
            const cv::Vec3b p = ca.at<cv::Vec3b>(r, u), q = cb.at<cv::Vec3b>(r, u);
            const double diff =
                (std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) +
                 std::abs(p[2] - q[2])) / 3.0;
            if (diff > max_color_diff) kind = 4;
          }
          ++counts[kind];
        }
      }
    }
  }
  const double total = static_cast<double>(counts[0] + counts[1] + counts[2] +
                                           counts[3] + counts[4]);
  auto pct = [&](int k) { return total > 0 ? 100.0 * counts[k] / total : 0.0; };
  std::printf(
      "| %s%s | %.1f | %.1f | %.1f | %.1f | %.1f | %lld frames, %.0f px |\n",
      place->name.c_str(), variant.empty() ? "" : (" (" + variant + ")").c_str(),
      pct(0), pct(1), pct(2), pct(3), pct(4),
      static_cast<long long>((*test)->NumFrames()), total);
  return 0;
}

}  // namespace
}  // namespace rir::sim

int main(int argc, char** argv) { return rir::sim::Run(argc, argv); }
