#pragma once
// One-pixel hole filling of a depth image, by the rule warp.h uses after a
// splat: an invalid pixel takes the mean depth of two opposite neighbours
// (left/right, up/down or one of the diagonals) whose depths agree within
// `max_relative_jump` of the nearer one; of several agreeing pairs the
// closest (smallest mean) wins. One pass over the input, so a hole wider
// than one pixel stays open, and a pixel is never filled across a depth
// discontinuity or grown outwards at a silhouette (that needs agreeing
// neighbours on both sides). Pixels on the image border stay as they are.
//
// Why: some real sensors deliver sparse depth registered to colour (APC's
// SR300 keeps about one pixel in four, in a regular grid). Stages that walk
// 4-connected pixels (propagation), lift keypoints at their pixel or join
// agreeing pixels into areas see dots there; the filled image is the dense
// surface those dots sample. On dense depth only isolated holes change.

#include <opencv2/core.hpp>

namespace rir {

// depth_m: CV_32FC1 metres, 0 (or non-finite) = invalid. Returns a new
// image; valid pixels keep their depth exactly. `filled` (optional) gets
// the number of pixels filled.
cv::Mat FillOnePixelDepthHoles(const cv::Mat& depth_m,
                               double max_relative_jump = 0.03,
                               int* filled = nullptr);

}  // namespace rir
