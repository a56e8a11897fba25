#pragma once
// Large unexplained regions of a labelled test view (paper §5.3, end):
// after conservative propagation, pixels with valid depth and no label
// that form a blob, not a line. A view with one is an annotation request:
// something is there that the place does not explain (a new object, a
// person, a moved object recognition missed, a surface training never saw).
//
// The unexplained mask (label 0, valid depth) is opened with the
// propagation's disk, so that the unlabelled lines along boundaries and
// specks go and blobs stay; each 8-connected component of the opened mask
// with at least min_area_fraction of the image's pixels is a region, its
// outline the external contour simplified to outline_tolerance_px.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace rir::recognition {

struct RegionOptions {
  // 1 % of the image: 3072 px at 640x480, an object of about 20 cm at 2 m.
  double min_area_fraction = 0.01;
  int opening_radius_px = 5;  // at 640 px width, scaled like the erosion
  double outline_tolerance_px = 1.5;
  // Share of a region in known-free space that makes it a request; 0 makes
  // every large region one.
  double min_free_share = 0.5;
};

struct UnexplainedRegion {
  int camera = 0;
  cv::Rect box_px;
  int64_t pixels = 0;
  // Of them, in known-free space (LabelFrame's free_space): the keyframes
  // saw through them, so something new stands there.
  int64_t free_pixels = 0;
  std::vector<cv::Point> outline_px;  // closed polygon, >= 3 vertices
  bool request = false;               // free_pixels >= min_free_share * pixels
};

// `labels` CV_32SC1, `depth` CV_32FC1, `free_space` CV_8UC1 or empty, all
// of one size. Regions in descending size.
std::vector<UnexplainedRegion> FindUnexplainedRegions(
    const cv::Mat& labels, const cv::Mat& depth, const cv::Mat& free_space,
    int camera, const RegionOptions& options);

}  // namespace rir::recognition
