#include "plugins/recognition/pipeline/test_place.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/core/utility.hpp>

#include "engine/vision/geometry/depth_holes.h"
#include "engine/vision/geometry/rigid3_estimator.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/trajectory_io.h"
#include "engine/vision/place/place_manifest.h"

namespace rir::recognition {

bool TestPlace::IsUnmovable(int32_t id) const {
  if (id >= 0 && static_cast<size_t>(id) < unmovable_by_id.size()) {
    return unmovable_by_id[static_cast<size_t>(id)] != 0;
  }
  const InstanceInfo* info = instances.Find(id);
  return info != nullptr && !info->movable;
}

StatusOr<LookupView> TestPlace::KeyframeView(int frame, int camera) const {
  RIR_ASSIGN_OR_RETURN(std::shared_ptr<const KeyframeImages> kf,
                       keyframes.Images(static_cast<size_t>(frame)));
  const RgbdImage& image = kf->images[static_cast<size_t>(camera)];
  // cv::Mat headers share the pixels: the view keeps them alive when the
  // cache lets the keyframe go.
  return LookupView{&keyframes.rig.cameras[static_cast<size_t>(camera)],
                    keyframes.WorldFromCamera(static_cast<size_t>(frame),
                                              static_cast<size_t>(camera)),
                    image.depth, image.color,
                    kf->labels[static_cast<size_t>(camera)]};
}

namespace {

// The keypoints of one keyframe image that lie on labelled pixels.
StatusOr<KeyframeFeatures> ExtractKeyframeFeatures(const TestPlace& place,
                                                   int frame, int camera,
                                                   const SiftOptions& sift) {
  RIR_ASSIGN_OR_RETURN(std::shared_ptr<const KeyframeImages> kf,
                       place.keyframes.Images(static_cast<size_t>(frame)));
  const Camera& cam = place.keyframes.rig.cameras[static_cast<size_t>(camera)];
  const RgbdImage& image = kf->images[static_cast<size_t>(camera)];
  KeyframeFeatures out;
  out.frame = frame, out.camera = camera;
  out.descriptors = cv::Mat(0, 128, CV_8U);
  const cv::Mat& labels = kf->labels[static_cast<size_t>(camera)];
  if (labels.empty()) return out;  // no propagated labels: nothing known
  RIR_ASSIGN_OR_RETURN(LiftedFeatures f,
                       ExtractLiftedSift(cam, image.color, image.depth, sift));
  const Rigid3d world_from_camera = place.keyframes.WorldFromCamera(
      static_cast<size_t>(frame), static_cast<size_t>(camera));
  std::vector<int> keep;
  for (size_t i = 0; i < f.keypoints.size(); ++i) {
    const cv::Point p(cvRound(f.keypoints[i].pt.x),
                      cvRound(f.keypoints[i].pt.y));
    if (p.x < 0 || p.y < 0 || p.x >= labels.cols || p.y >= labels.rows)
      continue;
    if (labels.at<int32_t>(p) == 0) continue;
    keep.push_back(static_cast<int>(i));
  }
  out.descriptors.create(static_cast<int>(keep.size()), f.descriptors.cols,
                         f.descriptors.type());
  for (size_t k = 0; k < keep.size(); ++k) {
    f.descriptors.row(keep[k]).copyTo(out.descriptors.row(static_cast<int>(k)));
    out.points_world.push_back(world_from_camera *
                               f.points_camera[static_cast<size_t>(keep[k])]);
    const cv::KeyPoint& kp = f.keypoints[static_cast<size_t>(keep[k])];
    out.unmovable.push_back(place.IsUnmovable(labels.at<int32_t>(
                                cv::Point(cvRound(kp.pt.x), cvRound(kp.pt.y))))
                                ? 1
                                : 0);
  }
  return out;
}

}  // namespace

StatusOr<std::shared_ptr<const TestPlace>> LoadTestPlace(
    const std::string& dir, const TestPlaceOptions& options) {
  auto place = std::make_shared<TestPlace>();
  place->dir = dir;
  place->sift = options.sift;
  RIR_ASSIGN_OR_RETURN(PlaceManifestFile manifest, ReadPlaceManifest(dir));
  place->manifest_made_by = manifest.made_by;
  const std::string hint = "graphs/build_place_model.yaml builds it";
  RIR_ASSIGN_OR_RETURN(std::string rig_path, manifest.Require("rig"));
  RIR_ASSIGN_OR_RETURN(place->rig, ReadRigYaml(rig_path));
  RIR_ASSIGN_OR_RETURN(std::string instances_path,
                       manifest.Require("instances"));
  RIR_ASSIGN_OR_RETURN(place->instances, ReadInstanceTable(instances_path));
  for (const auto& [id, info] : place->instances.instances) {
    if (id < 0 || id > 0xFFFF) continue;
    if (static_cast<size_t>(id) >= place->unmovable_by_id.size()) {
      place->unmovable_by_id.resize(static_cast<size_t>(id) + 1, 0);
    }
    place->unmovable_by_id[static_cast<size_t>(id)] = info.movable ? 0 : 1;
  }
  RIR_ASSIGN_OR_RETURN(std::string keyframes_dir,
                       manifest.Require("keyframes", hint));
  KeyframeLoadOptions load;
  load.cache_mb = options.keyframe_cache_mb;
  // The test stages work on depth with its one-pixel holes filled, the
  // keyframes' as the test frames' (Localize fills those): sparse sensor
  // depth (APC) is then the dense surface it samples (depth_holes.h).
  load.prepare = [](KeyframeImages* k) {
    for (RgbdImage& image : k->images) {
      image.depth = FillOnePixelDepthHoles(image.depth);
    }
  };
  RIR_ASSIGN_OR_RETURN(place->keyframes, LoadKeyframes(keyframes_dir, load));
  if (place->keyframes.frames.empty()) {
    return InvalidArgumentError(keyframes_dir + ": no keyframes");
  }
  RIR_RETURN_IF_ERROR(CheckRigMatchesPlace(place->keyframes.rig, *place,
                                           keyframes_dir + "/rig.yaml"));
  RIR_ASSIGN_OR_RETURN(place->index,
                       KeyframeIndex::Build(place->keyframes, options.index));
  place->base_height_m =
      place->keyframes.frames.front().world_from_base.translation.z();
  place->place_from_truth =
      PlaceFromTruth(place->keyframes, manifest.sequence, dir);

  const int cams = static_cast<int>(place->rig.cameras.size());
  const int frames = static_cast<int>(place->keyframes.frames.size());
  place->features.resize(static_cast<size_t>(frames * cams));
  std::vector<Status> errors(place->features.size());
  cv::parallel_for_(cv::Range(0, frames * cams), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      StatusOr<KeyframeFeatures> f =
          ExtractKeyframeFeatures(*place, i / cams, i % cams, place->sift);
      if (f.ok()) {
        place->features[static_cast<size_t>(i)] = std::move(*f);
      } else {
        errors[static_cast<size_t>(i)] = f.status();
      }
    }
  });
  for (size_t i = 0; i < errors.size(); ++i) {
    if (!errors[i].ok()) {
      return errors[i].WithContext(keyframes_dir + ": keyframe " +
                                   std::to_string(i / cams) + " camera " +
                                   std::to_string(i % cams));
    }
  }
  std::vector<cv::Mat> descriptors;
  int total = 0;
  for (const KeyframeFeatures& f : place->features) {
    descriptors.push_back(f.descriptors);
    total += f.descriptors.rows;
  }
  if (total < options.vocabulary_words) {
    return InvalidArgumentError(
        keyframes_dir + ": " + std::to_string(total) +
        " labelled keypoints in all keyframes, fewer than the vocabulary's " +
        std::to_string(options.vocabulary_words) + " words");
  }
  RIR_ASSIGN_OR_RETURN(place->vocabulary,
                       Vocabulary::Train(descriptors, options.vocabulary_words,
                                         20000, 1, &place->keyframe_bow));
  RIR_ASSIGN_OR_RETURN(std::string objects_dir,
                       manifest.Require("objects", hint));
  RIR_ASSIGN_OR_RETURN(place->library, LoadObjectLibrary(objects_dir));
  RIR_ASSIGN_OR_RETURN(ObjectDescriptorIndex index,
                       ObjectDescriptorIndex::Build(place->library));
  place->object_index =
      std::make_unique<ObjectDescriptorIndex>(std::move(index));
  return std::shared_ptr<const TestPlace>(std::move(place));
}

namespace {

Status CheckRigs(const Rig& test_rig, const Rig& place_rig,
                 const std::string& place_dir, const std::string& what) {
  const std::vector<Camera>& a = test_rig.cameras;
  const std::vector<Camera>& b = place_rig.cameras;
  if (a.size() != b.size()) {
    return InvalidArgumentError(what + ": " + std::to_string(a.size()) +
                                " cameras, but the place " + place_dir +
                                " has " + std::to_string(b.size()));
  }
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].name != b[i].name || a[i].width != b[i].width ||
        a[i].height != b[i].height) {
      return InvalidArgumentError(
          what + ": camera " + std::to_string(i) + " is " + a[i].name + " " +
          std::to_string(a[i].width) + "x" + std::to_string(a[i].height) +
          ", but the place " + place_dir + " has " + b[i].name + " " +
          std::to_string(b[i].width) + "x" + std::to_string(b[i].height));
    }
  }
  return Status::Ok();
}

}  // namespace

Status CheckRigMatchesPlace(const Rig& test_rig, const TestPlace& place,
                            const std::string& what) {
  return CheckRigs(test_rig, place.rig, place.dir, what);
}

StatusOr<Rig> CheckRigMatchesPlaceDir(const Rig& test_rig,
                                      const std::string& dir,
                                      const std::string& what) {
  RIR_ASSIGN_OR_RETURN(PlaceManifestFile manifest, ReadPlaceManifest(dir));
  RIR_ASSIGN_OR_RETURN(std::string rig_path, manifest.Require("rig"));
  RIR_ASSIGN_OR_RETURN(Rig rig, ReadRigYaml(rig_path));
  RIR_RETURN_IF_ERROR(CheckRigs(test_rig, rig, dir, what));
  return rig;
}

StatusOr<Rigid3d> PlaceFromTruth(const KeyframeSet& keyframes,
                                 const std::string& sequence,
                                 const std::string& place_dir) {
  if (sequence.empty()) {
    return FailedPreconditionError(
        place_dir +
        "/place.yaml: no `sequence` (the training frames), so "
        "the place's ground-truth frame is unknown");
  }
  const std::string& seq = sequence;
  RIR_ASSIGN_OR_RETURN(Trajectory truth,
                       ReadTumTrajectory(seq + "/groundtruth.txt"));
  std::error_code ec;
  const std::string true_rig_path =
      std::filesystem::exists(seq + "/rig_groundtruth.yaml", ec)
          ? seq + "/rig_groundtruth.yaml"
          : seq + "/rig.yaml";
  RIR_ASSIGN_OR_RETURN(Rig true_rig, ReadRigYaml(true_rig_path));
  if (true_rig.cameras.empty()) {
    return InvalidArgumentError(true_rig_path + ": no cameras");
  }
  const Rigid3d& true_c0 = true_rig.cameras[0].base_from_camera;
  const Rigid3d& place_c0 = keyframes.rig.cameras[0].base_from_camera;
  std::vector<Eigen::Vector3d> src, dst;
  for (const Keyframe& kf : keyframes.frames) {
    // The entry of the keyframe's own training frame (same timestamp as
    // written, to the microsecond): interpolating would blend the poses
    // either side of a turn on the spot.
    auto it = std::lower_bound(
        truth.entries.begin(), truth.entries.end(), kf.timestamp_s - 1e-5,
        [](const Trajectory::Entry& e, double t) { return e.timestamp_s < t; });
    if (it == truth.entries.end() ||
        std::abs(it->timestamp_s - kf.timestamp_s) > 1e-5) {
      continue;
    }
    const Rigid3d* gt = &it->pose;
    const Rigid3d a = *gt * true_c0;
    const Rigid3d b = kf.world_from_base * place_c0;
    for (const Eigen::Vector3d& p :
         {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1),
          Eigen::Vector3d(1, 0, 0)}) {
      src.push_back(a * p);
      dst.push_back(b * p);
    }
  }
  Rigid3d place_from_truth;
  if (src.size() < 6 || !FitRigid3d(src, dst, &place_from_truth)) {
    return FailedPreconditionError(
        seq + "/groundtruth.txt: fewer than two keyframes of " + place_dir +
        " have a ground-truth pose");
  }
  return place_from_truth;
}

}  // namespace rir::recognition
