#pragma once
// The per-pixel recall and precision of the paper (§7), at instance and at
// category level.
//
// Pixels evaluated: I = pixels with valid depth (> 0, finite) and a ground
// truth annotation (t_i != 0). N is the set of new objects: ground-truth
// instances whose status is "new". l_i = ∅ is predicted id 0. Then
//   δ_i       = (t_i ∉ N ∧ l_i = t_i) ∨ (t_i ∈ N ∧ l_i = ∅)
//   recall    = Σ_I δ_i / |I|
//   precision = Σ_I δ_i / Σ_I [(t_i ∉ N ∧ l_i ≠ ∅) ∨ (t_i ∈ N ∧ l_i = ∅)]
// exactly as written in the paper. Note what the formula implies: a label
// predicted on a new object lowers recall but is in neither sum of the
// precision; "no label" on a new object counts as a correct prediction.
//
// Instance level: "l_i = t_i" compares the ground-truth id with the ground
// truth id that the predicted id stands for (LabelMatch below: identity when
// both share one id space, or a map found by overlap when the predictions
// carry their own ids, e.g. global ids made by instance association).
// Category level: "l_i = t_i" compares the category names of the two ids
// (predicted table vs ground-truth table).
// "No new": the same sums over I without the pixels of new objects.
//
// Per image the counts are returned; per place they are summed pixel-wise
// (PixelCounts::operator+=), not averaged over images.

#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <set>
#include <string>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

struct PixelCounts {
  int64_t evaluated = 0;  // |I|
  int64_t correct = 0;    // Σ δ_i
  int64_t predicted = 0;  // the precision denominator
  // NaN when the denominator is 0 (nothing to evaluate / nothing predicted).
  double recall() const;
  double precision() const;
  PixelCounts& operator+=(const PixelCounts& o);
};

struct LabelScores {
  PixelCounts instance;
  PixelCounts category;
  PixelCounts instance_no_new;
  PixelCounts category_no_new;
  LabelScores& operator+=(const LabelScores& o);
};

// Which ground-truth id a predicted id stands for (instance level).
struct LabelMatch {
  // true: predicted id p stands for ground-truth id p.
  bool identity = true;
  // identity == false: predicted id -> ground-truth id; an id not in the
  // map stands for no ground-truth instance (never correct).
  std::map<int32_t, int32_t> predicted_to_truth;
  int32_t TruthOf(int32_t predicted) const;
};

// Ids of the new objects (status "new") of a ground-truth table.
std::set<int32_t> NewInstanceIds(const InstanceTable& truth);

class LabelEvaluator {
 public:
  // `truth` gives categories and the new set of ground-truth ids;
  // `predicted` the categories of predicted ids (may be the same table).
  LabelEvaluator(InstanceTable truth, InstanceTable predicted,
                 LabelMatch match);

  // Scores one image. truth_ids and predicted_ids: CV_32SC1, depth_m:
  // CV_32FC1, all of one size. Errors (kInvalidArgument, naming `image`):
  // type or size mismatch; a ground-truth id missing from the truth table,
  // or a predicted id missing from the predicted table (category unknown).
  StatusOr<LabelScores> Evaluate(const cv::Mat& truth_ids,
                                 const cv::Mat& depth_m,
                                 const cv::Mat& predicted_ids,
                                 const std::string& image = "image") const;

 private:
  InstanceTable truth_;
  InstanceTable predicted_;
  LabelMatch match_;
  std::set<int32_t> new_ids_;
};

// Accumulates, over many images, how many evaluated pixels (valid depth,
// t_i != 0) each predicted id shares with each ground-truth id, and turns it
// into a LabelMatch: every predicted id stands for the ground-truth id it
// overlaps most (ties: the smaller id). Many predicted ids may stand for one
// ground-truth id (fragmentation is not penalised at pixel level), but a
// predicted id that merges two objects is wrong on the smaller one.
class OverlapMatcher {
 public:
  Status Add(const cv::Mat& truth_ids, const cv::Mat& depth_m,
             const cv::Mat& predicted_ids, const std::string& image = "image");
  LabelMatch Match() const;

 private:
  std::map<int32_t, std::map<int32_t, int64_t>> counts_;  // pred -> truth -> n
};

}  // namespace rir
