#pragma once
// Ground-truth-free check of how well an RGB-D image's depth is registered
// to its colour: the chamfer distance from the depth image's occluding
// edges to the colour image's Canny edges, split into the image centre and
// its periphery. A lens model that is wrong for one of the two cameras (or
// for both differently) moves the periphery's depth edges away from their
// colour edges while the centre stays put; the signed radial part of the
// offset says which way: > 0 means the depth edges lie outward of the
// colour edges (the colour image is more barrel-distorted than the depth).
//
//   RIR_ASSIGN_OR_RETURN(EdgeRegistration e,
//       MeasureDatasetEdgeRegistration("../shared/data/real/7scenes-...", 2));
//   e.periphery.mean_px(), e.periphery.mean_radial_px(), e.centre...
//
// Only the near side of a depth step is an edge (the far side is the one a
// registration leaves in shadow), depth holes are not edges, and a depth
// edge with no colour edge within `max_distance_px` is counted as unmatched
// instead of adding a truncated distance (an edge between two surfaces of
// the same colour has no colour counterpart).

#include <cstdint>
#include <string>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

struct EdgeRegistrationOptions {
  double canny_low = 50, canny_high = 150;  // on the grey image, 0..255
  // A pixel is a depth edge when a 4-neighbour is farther by more than this
  // fraction of its depth.
  double depth_step_ratio = 0.05;
  double max_distance_px = 10;
  // Normalised image radius |((u - cx) / fx, (v - cy) / fy)| splitting the
  // centre (<=) from the periphery (>).
  double periphery_radius = 0.4;
  // Pixels this close to the image border are ignored (undistortion remaps
  // leave black or stretched borders).
  int border_px = 20;

  // Errors name the bad field and its value.
  Status Check() const;
};

struct EdgeRegistrationZone {
  int64_t matched = 0;    // depth-edge pixels with a colour edge in range
  int64_t unmatched = 0;  // depth-edge pixels without
  double sum_distance_px = 0;
  // Sum over matched pixels of (depth edge - nearest colour edge) along the
  // outward radial direction from the principal point.
  double sum_radial_px = 0;

  double mean_px() const;         // NaN without matched pixels
  double mean_radial_px() const;  // NaN without matched pixels
  double matched_fraction() const;
  void Add(const EdgeRegistrationZone& other);
};

struct EdgeRegistration {
  EdgeRegistrationZone centre, periphery;
  int images = 0;  // RGB-D images measured
  void Add(const EdgeRegistration& other);
};

// One image of `camera` (colour and depth of camera's size). Errors name
// the mismatching size or type.
StatusOr<EdgeRegistration> MeasureEdgeRegistration(
    const Camera& camera, const RgbdImage& image,
    const EdgeRegistrationOptions& options = {});

// Every `stride`-th frame of the dataset at `path` as the vision layer reads
// it (OpenDataset: for frame folders, after the reader's undistortion and
// depth registration), every camera of its rig. Errors name the dataset,
// the frame and the problem.
StatusOr<EdgeRegistration> MeasureDatasetEdgeRegistration(
    const std::string& path, int stride,
    const EdgeRegistrationOptions& options = {});

}  // namespace rir
