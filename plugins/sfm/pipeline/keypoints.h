#pragma once
// Per-frame keypoint extraction for SfM: lifted SIFT (vision layer) for every
// camera image of a rig frame, plus the colour of each keypoint for the
// sparse map. The payload of sfm/Keypoints (type key "rir.sfm.FrameKeypoints").

#include <memory>

#include "engine/runtime/status.h"
#include "engine/vision/features/sift.h"
#include "engine/vision/types.h"
#include "plugins/sfm/pipeline/panoramic_sfm.h"

namespace rir::sfm {

// One LiftedFeatures per rig camera. An image with empty colour or depth (a
// blocked or missing camera) gives no keypoints, not an error; images whose
// size does not match their camera, or a frame with the wrong number of
// images, are errors naming the tick and camera.
StatusOr<FrameKeypoints> ExtractFrameKeypoints(const Rig& rig,
                                               const RigFrame& frame,
                                               const SiftOptions& options);

// Moves every image's descriptors and cv::KeyPoints, and the frame's coarse
// depth maps, into `store` (which also caches them, up to its budget) and
// records the store and the ids in the frame (FrameKeypoints::store,
// store_ids, coarse_depth_id); the points and colours stay in the frame.
// Errors (the store cannot write) name the tick.
Status SpillToStore(const std::shared_ptr<FeatureStore>& store,
                    FrameKeypoints* frame);

}  // namespace rir::sfm

RIR_DECLARE_TYPE_KEY(rir::sfm::FrameKeypoints, "rir.sfm.FrameKeypoints");
