#pragma once
// What a test run reads of a place directory (design §6, paper §5): the
// calibrated rig, the instance table, the keyframes with their overlap
// index and, per keyframe image, its lifted SIFT keypoints on unmovable
// structure (localisation's references, lifted to world once), and the
// object library with its descriptor index. Built once per run and shared,
// read-only, by the recognition nodes.

#include <memory>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/features/sift.h"
#include "engine/vision/features/vocabulary.h"
#include "engine/vision/labels/label_lookup.h"
#include "engine/vision/place/keyframe_index.h"
#include "engine/vision/place/keyframes.h"
#include "engine/vision/place/object_library.h"
#include "engine/vision/types.h"

namespace rir::recognition {

// Keypoints of one keyframe image on labelled pixels, in world
// coordinates, and whether each lies on unmovable structure (an instance
// whose `movable` is false).
struct KeyframeFeatures {
  int frame = 0, camera = 0;
  cv::Mat descriptors;                        // N x 128, CV_8U
  std::vector<Eigen::Vector3d> points_world;  // N
  std::vector<uint8_t> unmovable;             // N
};

struct TestPlaceOptions {
  // For the keyframes' keypoints and the test images' (sift.h).
  SiftOptions sift = TestPhaseSift();
  KeyframeIndexOptions index;
  // Words of the keyframe vocabulary: 500, as the SfM's loop search.
  int vocabulary_words = 500;
  // Decoded keyframe images kept in memory (KeyframeLoadOptions::cache_mb);
  // Localize's `keyframe_cache_mb` changes it for a run.
  double keyframe_cache_mb = KeyframeLoadOptions().cache_mb;
};

struct TestPlace {
  std::string dir;
  std::string manifest_made_by;  // place.yaml's made_by
  SiftOptions sift;              // of `features`; test images use the same
  Rig rig;                       // calibrated_rig.yaml
  InstanceTable instances;       // instances.yaml
  KeyframeSet keyframes;
  KeyframeIndex index;
  // Per keyframe image (frame-major, camera-minor), see KeyframeFeatures.
  std::vector<KeyframeFeatures> features;
  // Relocalisation's retrieval (relocalize.h): a vocabulary learned from
  // the keyframes' descriptors at load (the SfM's loop-search vocabulary
  // is not stored in the place) and each keyframe image's tf-idf vector,
  // indexed as `features`.
  Vocabulary vocabulary;
  std::vector<BowVector> keyframe_bow;
  ObjectLibrary library;
  std::unique_ptr<ObjectDescriptorIndex> object_index;
  double base_height_m = 0.0;  // the keyframes' base z (planar training)
  // PlaceFromTruth's result, computed once at load: the mapping, or why
  // there is none (a place without a recorded training sequence).
  StatusOr<Rigid3d> place_from_truth = Rigid3d();

  const KeyframeFeatures& Features(int frame, int camera) const {
    return features[static_cast<size_t>(frame) * rig.cameras.size() +
                    static_cast<size_t>(camera)];
  }
  // Per instance id (label maps are 16-bit), 1 when unmovable: the warps
  // ask per pixel, a table lookup instead of the instance map's search.
  // Filled at load; ids beyond it (or a TestPlace built by hand) are looked
  // up in `instances`.
  std::vector<uint8_t> unmovable_by_id;
  bool IsUnmovable(int32_t id) const;
  // Keyframe image (frame, camera) as a lookup source (label_lookup.h);
  // `labels` is empty when the image has no propagated labels. Reads the
  // keyframe when the cache does not hold it; errors name the file.
  StatusOr<LookupView> KeyframeView(int frame, int camera) const;
};

// Reads PLACE/place.yaml and what it lists. Errors name the file: a place
// without place.yaml, of another format version, or missing keyframes/
// objects (graphs/build_place_model.yaml makes them); keyframes whose rig
// differs from the calibrated rig.
StatusOr<std::shared_ptr<const TestPlace>> LoadTestPlace(
    const std::string& dir, const TestPlaceOptions& options);

// The test sequence's rig must be the place's (same camera names and image
// sizes, in order): errors name `what` and the first difference.
Status CheckRigMatchesPlace(const Rig& test_rig, const TestPlace& place,
                            const std::string& what);
// The same against the calibrated rig of the place directory `dir`
// (place.yaml's `rig`), without loading the place; returns that rig.
StatusOr<Rig> CheckRigMatchesPlaceDir(const Rig& test_rig,
                                      const std::string& dir,
                                      const std::string& what);

// The rigid transform from the ground-truth world of the place's training
// sequence (`sequence`, place.yaml's: groundtruth.txt, and
// rig_groundtruth.yaml when the rig was perturbed, else rig.yaml) to the
// place's world (SfM's gauge): least squares over the keyframes' camera-0
// poses (centre and points 1 m along two axes of each). Identity up to
// noise for a place trained on ground-truth poses. Used to start a test
// run from a sequence's ground truth and to score localisation. Errors
// name place.yaml or the training sequence's files.
StatusOr<Rigid3d> PlaceFromTruth(const KeyframeSet& keyframes,
                                 const std::string& sequence,
                                 const std::string& place_dir);

}  // namespace rir::recognition
