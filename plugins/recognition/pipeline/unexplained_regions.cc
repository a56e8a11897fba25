#include "plugins/recognition/pipeline/unexplained_regions.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace rir::recognition {

std::vector<UnexplainedRegion> FindUnexplainedRegions(const cv::Mat& labels,
                                                      const cv::Mat& depth,
                                                      const cv::Mat& free_space,
                                                      int camera,
                                                      const RegionOptions& o) {
  cv::Mat unexplained = (labels == 0) & (depth > 0.0f);
  const int r =
      static_cast<int>(std::lround(o.opening_radius_px * labels.cols / 640.0));
  if (r > 0) {
    const cv::Mat disk = cv::getStructuringElement(
        cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
    cv::morphologyEx(unexplained, unexplained, cv::MORPH_OPEN, disk);
  }
  cv::Mat component, stats, centroids;
  const int n = cv::connectedComponentsWithStats(unexplained, component, stats,
                                                 centroids, 8, CV_32S);
  const double min_px = o.min_area_fraction * labels.total();
  std::vector<UnexplainedRegion> regions;
  for (int c = 1; c < n; ++c) {
    if (stats.at<int>(c, cv::CC_STAT_AREA) < min_px) continue;
    UnexplainedRegion region;
    region.camera = camera;
    region.box_px = cv::Rect(stats.at<int>(c, cv::CC_STAT_LEFT),
                             stats.at<int>(c, cv::CC_STAT_TOP),
                             stats.at<int>(c, cv::CC_STAT_WIDTH),
                             stats.at<int>(c, cv::CC_STAT_HEIGHT));
    region.pixels = stats.at<int>(c, cv::CC_STAT_AREA);
    const cv::Mat mask = component(region.box_px) == c;
    if (!free_space.empty()) {
      region.free_pixels =
          cv::countNonZero(mask & (free_space(region.box_px) != 0));
    }
    region.request = region.free_pixels >=
                     o.min_free_share * static_cast<double>(region.pixels);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE,
                     region.box_px.tl());
    if (contours.empty()) continue;
    const auto largest = std::max_element(
        contours.begin(), contours.end(), [](const auto& a, const auto& b) {
          return cv::contourArea(a) < cv::contourArea(b);
        });
    cv::approxPolyDP(*largest, region.outline_px, o.outline_tolerance_px, true);
    if (region.outline_px.size() < 3) region.outline_px = *largest;
    if (region.outline_px.size() < 3) continue;
    regions.push_back(std::move(region));
  }
  std::sort(regions.begin(), regions.end(),
            [](const UnexplainedRegion& a, const UnexplainedRegion& b) {
              return a.pixels > b.pixels;
            });
  return regions;
}

}  // namespace rir::recognition
