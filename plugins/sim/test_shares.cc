#include "plugins/sim/test_shares.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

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

}  // namespace

StatusOr<PixelShares> MeasureTestShares(const Place& place, SimOptions options,
                                        double max_color_diff) {
  options.phase = Phase::kTest;
  RIR_ASSIGN_OR_RETURN(auto test, Simulator::Create(place, options));
  RIR_ASSIGN_OR_RETURN(auto relit,
                       Simulator::Create(TrainingLight(place), options));
  const InstanceTable& table = test->scene().instances;
  PixelShares out;
  for (int64_t t = 0; t < test->NumFrames(); ++t) {
    RIR_ASSIGN_OR_RETURN(RigFrame a, test->RenderFrame(t));
    RIR_ASSIGN_OR_RETURN(RigFrame b, relit->RenderFrame(t));
    ++out.frames;
    for (size_t c = 0; c < a.images.size(); ++c) {
      const cv::Mat& depth = a.images[c].depth;
      const cv::Mat& ids = a.labels[c]->ids;
      const cv::Mat& lit = a.images[c].color;
      const cv::Mat& trained = b.images[c].color;
      for (int r = 0; r < depth.rows; ++r) {
        for (int u = 0; u < depth.cols; ++u) {
          const int32_t id = ids.at<int32_t>(r, u);
          if (depth.at<float>(r, u) <= 0 || id == 0) continue;
          const InstanceInfo* info = table.Find(id);
          if (info == nullptr) continue;
          if (info->status == "new") {
            ++out.added;
            continue;
          }
          if (info->status == "moved") {
            ++out.moved;
            continue;
          }
          const cv::Vec3b p = lit.at<cv::Vec3b>(r, u);
          const cv::Vec3b q = trained.at<cv::Vec3b>(r, u);
          const double diff = (std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) +
                               std::abs(p[2] - q[2])) /
                              3.0;
          if (diff > max_color_diff) {
            ++out.relit;
          } else if (info->movable) {
            ++out.static_movable;
          } else {
            ++out.static_unmovable;
          }
        }
      }
    }
  }
  return out;
}

std::string SharesRow(const std::string& label, const PixelShares& s) {
  const double total = static_cast<double>(s.total());
  auto pct = [&](int64_t n) { return total > 0 ? 100.0 * n / total : 0.0; };
  char row[256];
  std::snprintf(row, sizeof(row),
                "| %s | %.1f | %.1f | %.1f | %.1f | %.1f | %lld frames, %lld "
                "px |",
                label.c_str(), pct(s.static_unmovable), pct(s.static_movable),
                pct(s.moved), pct(s.added), pct(s.relit),
                static_cast<long long>(s.frames),
                static_cast<long long>(s.total()));
  return row;
}

}  // namespace rir::sim
