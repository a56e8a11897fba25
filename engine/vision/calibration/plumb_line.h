#pragma once
// Ground-truth-free estimate of a lens' radial distortion from the colour
// images alone (the plumb-line method: straight edges of the world, such as
// cabinet and door edges, must image as straight lines through a pinhole).
// Long Canny edge chains are cut into pieces of `piece_px` pixels; for each
// candidate k1 the pieces' points are undistorted (OpenCV model, k1 only)
// and the RMS distance of each piece to its own best-fit line is taken.
// Pieces that are not straight under any candidate (curved objects) are
// left out, so every candidate is scored on the same pieces; the best k1 is
// the one with the smallest mean RMS.
//
//   RIR_ASSIGN_OR_RETURN(PlumbLineScan s, ScanPlumbLine(images, camera,
//                                                       {-0.3, ..., 0.1}));
//   s.best_k1, s.mean_rms_px[i] for s.k1[i]
//
// It sees the lens of the images it is given only: for a depth camera's
// lens use the edge registration check (edge_registration.h), which sees
// the difference of the two lenses.

#include <opencv2/core.hpp>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

struct PlumbLineOptions {
  double canny_low = 50, canny_high = 150;
  int piece_px = 200;  // edge pixels per piece (its chord is about as long)
  // A piece counts when its RMS is below this under its best candidate.
  double max_straight_rms_px = 0.8;
  // Only pieces whose farthest point is beyond this normalised radius: the
  // centre carries no distortion signal.
  double min_radius = 0.3;
  Status Check() const;
};

struct PlumbLineScan {
  std::vector<double> k1;           // the candidates, as given
  std::vector<double> mean_rms_px;  // per candidate, over the same pieces
  int pieces = 0;                   // straight pieces scored
  double best_k1 = 0;
};

// `gray_images`: CV_8UC1 of camera's size, as the lens recorded them (not
// undistorted). Errors: no candidates, an image of the wrong size or type
// (its index), or no straight piece in any image.
StatusOr<PlumbLineScan> ScanPlumbLine(const std::vector<cv::Mat>& gray_images,
                                      const Camera& camera,
                                      const std::vector<double>& k1_candidates,
                                      const PlumbLineOptions& options = {});

}  // namespace rir
