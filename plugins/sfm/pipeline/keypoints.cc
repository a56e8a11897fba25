#include "plugins/sfm/pipeline/keypoints.h"

#include <string>

#include "engine/vision/features/feature_store.h"

namespace rir::sfm {

StatusOr<FrameKeypoints> ExtractFrameKeypoints(const Rig& rig,
                                               const RigFrame& frame,
                                               const SiftOptions& options) {
  const std::string where = "tick " + std::to_string(frame.tick);
  if (frame.images.size() != rig.cameras.size()) {
    return InvalidArgumentError(
        where + ": " + std::to_string(frame.images.size()) +
        " images for a rig of " + std::to_string(rig.cameras.size()) +
        " cameras");
  }
  FrameKeypoints out;
  out.tick = frame.tick;
  out.timestamp_s = frame.timestamp_s;
  out.images.resize(rig.cameras.size());
  out.colors.resize(rig.cameras.size());
  out.coarse_depth.resize(rig.cameras.size());
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    const RgbdImage& image = frame.images[c];
    if (image.color.empty() || image.depth.empty()) continue;
    StatusOr<LiftedFeatures> f =
        ExtractLiftedSift(rig.cameras[c], image.color, image.depth, options);
    if (!f.ok()) {
      return f.status().WithContext(where + ": camera " + rig.cameras[c].name);
    }
    out.colors[c].reserve(f->keypoints.size());
    for (const cv::KeyPoint& k : f->keypoints) {
      const cv::Point p(cvRound(k.pt.x), cvRound(k.pt.y));
      out.colors[c].push_back(image.color.channels() == 3
                                  ? image.color.at<cv::Vec3b>(p)
                                  : cv::Vec3b::all(image.color.at<uchar>(p)));
    }
    out.images[c] = std::move(*f);
    out.coarse_depth[c] = MakeCoarseDepth(image.depth);
  }
  return out;
}

Status SpillToStore(const std::shared_ptr<FeatureStore>& store,
                    FrameKeypoints* frame) {
  frame->store_ids.assign(frame->images.size(), -1);
  for (size_t c = 0; c < frame->images.size(); ++c) {
    LiftedFeatures& f = frame->images[c];
    if (f.points_camera.empty()) continue;
    // The store gets a copy of the points (it hands out whole features for
    // alignment); the frame keeps its own for BA and the sparse map.
    LiftedFeatures moved;
    moved.keypoints = std::move(f.keypoints);
    moved.descriptors = f.descriptors;
    moved.points_camera = f.points_camera;
    moved.num_detected = f.num_detected;
    f.keypoints = {};
    f.descriptors = cv::Mat();
    StatusOr<int64_t> id = store->Put(std::move(moved));
    if (!id.ok()) {
      return id.status().WithContext("tick " + std::to_string(frame->tick) +
                                     ", image " + std::to_string(c));
    }
    frame->store_ids[c] = *id;
  }
  // The coarse depth (~14 KB per 640x480 image) goes too: the SfM reads it
  // only when it checks a pair.
  if (!frame->coarse_depth.empty()) {
    StatusOr<int64_t> id =
        store->PutCoarseDepth(std::move(frame->coarse_depth));
    if (!id.ok()) {
      return id.status().WithContext("tick " + std::to_string(frame->tick) +
                                     ", coarse depth");
    }
    frame->coarse_depth = {};
    frame->coarse_depth_id = *id;
  }
  frame->store = store;
  return Status::Ok();
}

}  // namespace rir::sfm
