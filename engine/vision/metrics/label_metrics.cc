#include "engine/vision/metrics/label_metrics.h"

#include <cmath>
#include <limits>
#include <utility>

namespace rir {
namespace {

double Ratio(int64_t num, int64_t den) {
  if (den == 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(num) / static_cast<double>(den);
}

Status CheckInputs(const cv::Mat& truth_ids, const cv::Mat& depth_m,
                   const cv::Mat& predicted_ids, const std::string& image) {
  if (truth_ids.type() != CV_32SC1) {
    return InvalidArgumentError(image +
                                ": ground-truth labels must be CV_32SC1");
  }
  if (predicted_ids.type() != CV_32SC1) {
    return InvalidArgumentError(image + ": predicted labels must be CV_32SC1");
  }
  if (depth_m.type() != CV_32FC1) {
    return InvalidArgumentError(image + ": depth must be CV_32FC1 metres");
  }
  if (truth_ids.size() != depth_m.size() ||
      truth_ids.size() != predicted_ids.size()) {
    return InvalidArgumentError(image + ": sizes differ: ground truth " +
                                std::to_string(truth_ids.cols) + "x" +
                                std::to_string(truth_ids.rows) + ", depth " +
                                std::to_string(depth_m.cols) + "x" +
                                std::to_string(depth_m.rows) + ", predicted " +
                                std::to_string(predicted_ids.cols) + "x" +
                                std::to_string(predicted_ids.rows));
  }
  return Status::Ok();
}

bool ValidDepth(float d) { return std::isfinite(d) && d > 0.0f; }

// Adds one pixel to `counts` by the §7 formula; `same` is l_i = t_i at the
// level being scored.
void Score(bool is_new, bool predicted, bool same, PixelCounts* counts) {
  ++counts->evaluated;
  const bool correct = is_new ? !predicted : (predicted && same);
  if (correct) ++counts->correct;
  if ((!is_new && predicted) || (is_new && !predicted)) ++counts->predicted;
}

}  // namespace

double PixelCounts::recall() const { return Ratio(correct, evaluated); }
double PixelCounts::precision() const { return Ratio(correct, predicted); }

PixelCounts& PixelCounts::operator+=(const PixelCounts& o) {
  evaluated += o.evaluated;
  correct += o.correct;
  predicted += o.predicted;
  return *this;
}

LabelScores& LabelScores::operator+=(const LabelScores& o) {
  instance += o.instance;
  category += o.category;
  instance_no_new += o.instance_no_new;
  category_no_new += o.category_no_new;
  return *this;
}

int32_t LabelMatch::TruthOf(int32_t predicted) const {
  if (identity) return predicted;
  auto it = predicted_to_truth.find(predicted);
  return it == predicted_to_truth.end() ? 0 : it->second;
}

std::set<int32_t> NewInstanceIds(const InstanceTable& truth) {
  std::set<int32_t> ids;
  for (const auto& [id, info] : truth.instances) {
    if (info.status == "new") ids.insert(id);
  }
  return ids;
}

LabelEvaluator::LabelEvaluator(InstanceTable truth, InstanceTable predicted,
                               LabelMatch match)
    : truth_(std::move(truth)),
      predicted_(std::move(predicted)),
      match_(std::move(match)),
      new_ids_(NewInstanceIds(truth_)) {}

StatusOr<LabelScores> LabelEvaluator::Evaluate(const cv::Mat& truth_ids,
                                               const cv::Mat& depth_m,
                                               const cv::Mat& predicted_ids,
                                               const std::string& image) const {
  RIR_RETURN_IF_ERROR(CheckInputs(truth_ids, depth_m, predicted_ids, image));
  LabelScores scores;
  // Looking categories up per pixel would dominate the cost; ids repeat in
  // long runs, so remember the last lookups.
  int32_t last_t = 0, last_l = 0;
  const std::string* cat_t = nullptr;
  const std::string* cat_l = nullptr;
  for (int r = 0; r < truth_ids.rows; ++r) {
    const int32_t* t_row = truth_ids.ptr<int32_t>(r);
    const int32_t* l_row = predicted_ids.ptr<int32_t>(r);
    const float* d_row = depth_m.ptr<float>(r);
    for (int c = 0; c < truth_ids.cols; ++c) {
      const int32_t t = t_row[c];
      if (t == 0 || !ValidDepth(d_row[c])) continue;
      const int32_t l = l_row[c];
      if (t != last_t || cat_t == nullptr) {
        const InstanceInfo* info = truth_.Find(t);
        if (info == nullptr) {
          return InvalidArgumentError(
              image + ": ground-truth id " + std::to_string(t) + " at (" +
              std::to_string(c) + ", " + std::to_string(r) +
              ") is not in the ground-truth instance table");
        }
        last_t = t;
        cat_t = &info->category;
      }
      const bool predicted = l != 0;
      if (predicted && (l != last_l || cat_l == nullptr)) {
        const InstanceInfo* info = predicted_.Find(l);
        if (info == nullptr) {
          return InvalidArgumentError(
              image + ": predicted id " + std::to_string(l) + " at (" +
              std::to_string(c) + ", " + std::to_string(r) +
              ") is not in the predicted instance table");
        }
        last_l = l;
        cat_l = &info->category;
      }
      const bool is_new = new_ids_.count(t) > 0;
      const bool same_instance = predicted && match_.TruthOf(l) == t;
      const bool same_category = predicted && *cat_l == *cat_t;
      Score(is_new, predicted, same_instance, &scores.instance);
      Score(is_new, predicted, same_category, &scores.category);
      if (!is_new) {
        Score(false, predicted, same_instance, &scores.instance_no_new);
        Score(false, predicted, same_category, &scores.category_no_new);
      }
    }
  }
  return scores;
}

Status OverlapMatcher::Add(const cv::Mat& truth_ids, const cv::Mat& depth_m,
                           const cv::Mat& predicted_ids,
                           const std::string& image) {
  RIR_RETURN_IF_ERROR(CheckInputs(truth_ids, depth_m, predicted_ids, image));
  for (int r = 0; r < truth_ids.rows; ++r) {
    const int32_t* t_row = truth_ids.ptr<int32_t>(r);
    const int32_t* l_row = predicted_ids.ptr<int32_t>(r);
    const float* d_row = depth_m.ptr<float>(r);
    for (int c = 0; c < truth_ids.cols; ++c) {
      if (t_row[c] == 0 || l_row[c] == 0 || !ValidDepth(d_row[c])) continue;
      ++counts_[l_row[c]][t_row[c]];
    }
  }
  return Status::Ok();
}

LabelMatch OverlapMatcher::Match() const {
  LabelMatch match;
  match.identity = false;
  for (const auto& [pred, per_truth] : counts_) {
    int32_t best = 0;
    int64_t best_n = -1;
    for (const auto& [truth, n] : per_truth) {  // ascending ids: ties -> min
      if (n > best_n) {
        best = truth;
        best_n = n;
      }
    }
    match.predicted_to_truth[pred] = best;
  }
  return match;
}

}  // namespace rir
