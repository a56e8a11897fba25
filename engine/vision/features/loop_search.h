#pragma once
// Loop candidates by bag of words (paper §4.3) that scale to the tea area's
// 85,628 images: every image's best earlier images by tf-idf cosine, over
// all cameras and times. The scores of all pairs are computed as dense
// matrix products (Eigen, float) in blocks of images, so no N x N matrix is
// ever held; each image keeps a short list of its best float scores, which
// are then re-scored exactly (BowScore, double) and selected as the sparse
// scorer did. With 500 words most images contain most words (the kitchen:
// ~300 distinct words of ~450 keypoints), so an inverted index would prune
// almost nothing; the products do the same work at matrix speed.

#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/features/vocabulary.h"

namespace rir {

struct LoopSearchOptions {
  int num_cameras = 1;  // image i is frame i / num_cameras, camera i % ...
  int candidates_per_image = 2;  // best earlier images kept per image
  double min_score = 0.05;       // exact tf-idf cosine
  int min_frame_gap = 5;  // same-camera pairs closer in frames are skipped
  // Images per block of the products (memory: block^2 floats).
  int block_images = 1024;
  int num_threads = 2;
};

struct LoopCandidate {
  int image_a = 0, image_b = 0;  // image_a < image_b
  double score = 0;              // BowScore (exact)
};

// For every image b, its `candidates_per_image` best images a < b of
// another frame (and, for the same camera, at least `min_frame_gap` frames
// earlier) scoring at least `min_score`, best first; grouped by b in
// increasing order. The float short list holds 8 more than are selected, so
// a candidate is lost only if 9 images tie with it within float rounding
// (~1e-6). Errors: options out of range, a matrix of another shape.
StatusOr<std::vector<LoopCandidate>> FindLoopCandidates(
    const BowMatrix& bow, const LoopSearchOptions& options);

// The scorer it replaced, kept as the reference of tests and benchmarks:
// every pair scored by BowScore, O(N^2) exact double sums.
std::vector<LoopCandidate> FindLoopCandidatesExhaustive(
    const BowMatrix& bow, const LoopSearchOptions& options);

}  // namespace rir
