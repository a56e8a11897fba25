#pragma once
// A RANSAC template in the style of COLMAP's optim/ransac.h.
//
// An estimator is a class with:
//   using X_t = ...;  // type of one datum of the first set (e.g. a source
//   point) using Y_t = ...;  // type of one datum of the second set (its match)
//   using M_t = ...;  // the model
//   static constexpr int kMinNumSamples = N;  // data needed for one model
//   // Zero or more models from x.size() == y.size() >= kMinNumSamples data
//   // (exactly kMinNumSamples in the sampling loop; all inliers when the
//   // caller refines). Degenerate samples give no model.
//   void Estimate(const std::vector<X_t>& x, const std::vector<Y_t>& y,
//                 std::vector<M_t>* models) const;
//   // One SQUARED residual per datum (units^2 of RansacOptions::max_error).
//   void Residuals(const std::vector<X_t>& x, const std::vector<Y_t>& y,
//                  const M_t& model, std::vector<double>* residuals) const;
//
// The datum i is an inlier of a model when residual_i <= max_error^2. The
// best model has the most inliers, ties broken by the smaller sum of
// inlier residuals. The run is deterministic given RansacOptions::random_seed
// (same data, same options -> same report) and independent of other threads.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "engine/runtime/status.h"

namespace rir {

struct RansacOptions {
  // Inlier threshold on the residual, in the estimator's residual units
  // (metres for the rigid 3D estimator). Must be > 0.
  double max_error = 0.01;
  // The inlier ratio assumed at worst; caps the trials at the number needed
  // for this ratio (0 < ratio <= 1).
  double min_inlier_ratio = 0.1;
  // Probability that at least one all-inlier sample is drawn (0 < c < 1).
  double confidence = 0.999;
  // Multiplies the adaptive trial count, as a margin for noisy inliers (>= 1).
  double dyn_num_trials_multiplier = 3.0;
  // Bounds on the number of sampling trials (0 <= min <= max, max >= 1).
  int min_num_trials = 0;
  int max_num_trials = 10000;
  // Seed of the sampler: equal seeds give equal reports.
  uint64_t random_seed = 0;

  // OK, or "Invalid RansacOptions. max_error = -1. Violated constraint: ...".
  Status Check() const;
};

template <typename Model>
struct RansacReport {
  // A model with at least kMinNumSamples inliers was found.
  bool success = false;
  // Sampling trials run (each draws one minimal sample).
  int num_trials = 0;
  struct Support {
    size_t num_inliers = 0;
    // Sum of the squared residuals of the inliers.
    double residual_sum = std::numeric_limits<double>::max();
  } support;
  // One entry per datum: 1 = inlier of `model`, 0 = outlier.
  std::vector<char> inlier_mask;
  // The best model (meaningful only when success).
  Model model{};
};

// Number of trials needed to draw one all-inlier sample of `sample_size`
// with probability `confidence` when the inlier ratio is `inlier_ratio`,
// times `multiplier`; at least 1, saturating at max int.
inline int RansacNumTrials(size_t sample_size, double inlier_ratio,
                           double confidence, double multiplier) {
  const double p_all_inliers = std::pow(inlier_ratio, sample_size);
  if (p_all_inliers >= 1.0) return 1;
  if (p_all_inliers <= 0.0) return std::numeric_limits<int>::max();
  const double n = std::log(1.0 - confidence) / std::log(1.0 - p_all_inliers);
  const double trials = std::ceil(n * multiplier);
  if (!(trials < static_cast<double>(std::numeric_limits<int>::max()))) {
    return std::numeric_limits<int>::max();
  }
  return std::max(1, static_cast<int>(trials));
}

template <typename Estimator>
class Ransac {
 public:
  using X_t = typename Estimator::X_t;
  using Y_t = typename Estimator::Y_t;
  using M_t = typename Estimator::M_t;
  using Report = RansacReport<M_t>;

  // `options` must pass Check() (asserted by Estimate: an invalid option
  // gives an unsuccessful report, never undefined behaviour).
  explicit Ransac(const RansacOptions& options, Estimator estimator = {})
      : options_(options), estimator_(std::move(estimator)) {}

  Report Estimate(const std::vector<X_t>& x, const std::vector<Y_t>& y) const {
    constexpr size_t kS = static_cast<size_t>(Estimator::kMinNumSamples);
    Report report;
    const size_t n = x.size();
    if (!options_.Check().ok() || y.size() != n || n < kS) return report;

    const double max_residual = options_.max_error * options_.max_error;
    const int trials_cap = std::min(
        options_.max_num_trials,
        RansacNumTrials(kS, options_.min_inlier_ratio, options_.confidence,
                        options_.dyn_num_trials_multiplier));
    int dyn_max_trials = std::max(trials_cap, options_.min_num_trials);

    std::mt19937_64 rng(options_.random_seed);
    std::vector<X_t> x_sample(kS);
    std::vector<Y_t> y_sample(kS);
    std::vector<size_t> sample(kS);
    std::vector<M_t> models;
    std::vector<double> residuals(n);

    for (report.num_trials = 0; report.num_trials < dyn_max_trials;) {
      ++report.num_trials;
      DrawSample(n, &rng, &sample);
      for (size_t i = 0; i < kS; ++i) {
        x_sample[i] = x[sample[i]];
        y_sample[i] = y[sample[i]];
      }
      models.clear();
      estimator_.Estimate(x_sample, y_sample, &models);
      for (const M_t& model : models) {
        estimator_.Residuals(x, y, model, &residuals);
        typename Report::Support support;
        support.residual_sum = 0.0;
        for (size_t i = 0; i < n; ++i) {
          if (residuals[i] <= max_residual) {
            ++support.num_inliers;
            support.residual_sum += residuals[i];
          }
        }
        if (!IsBetter(support, report.support)) continue;
        report.support = support;
        report.model = model;
        report.success = support.num_inliers >= kS;
        const double ratio = static_cast<double>(support.num_inliers) / n;
        dyn_max_trials = std::max(
            options_.min_num_trials,
            std::min(trials_cap,
                     RansacNumTrials(kS, ratio, options_.confidence,
                                     options_.dyn_num_trials_multiplier)));
      }
    }
    if (report.success) {
      report.inlier_mask = InlierMask(x, y, report.model);
    }
    return report;
  }

  // 1 where the datum is an inlier of `model` under max_error.
  std::vector<char> InlierMask(const std::vector<X_t>& x,
                               const std::vector<Y_t>& y,
                               const M_t& model) const {
    std::vector<double> residuals;
    estimator_.Residuals(x, y, model, &residuals);
    const double max_residual = options_.max_error * options_.max_error;
    std::vector<char> mask(residuals.size());
    for (size_t i = 0; i < residuals.size(); ++i) {
      mask[i] = residuals[i] <= max_residual ? 1 : 0;
    }
    return mask;
  }

  static bool IsBetter(const typename Report::Support& a,
                       const typename Report::Support& b) {
    if (a.num_inliers != b.num_inliers) return a.num_inliers > b.num_inliers;
    return a.residual_sum < b.residual_sum;
  }

 private:
  // kS distinct indices in [0, n), uniformly, by rejection (kS << n).
  static void DrawSample(size_t n, std::mt19937_64* rng,
                         std::vector<size_t>* sample) {
    for (size_t i = 0; i < sample->size(); ++i) {
      size_t candidate;
      bool duplicate;
      do {
        candidate = static_cast<size_t>((*rng)() % n);
        duplicate = std::find(sample->begin(), sample->begin() + i,
                              candidate) != sample->begin() + i;
      } while (duplicate);
      (*sample)[i] = candidate;
    }
  }

  RansacOptions options_;
  Estimator estimator_;
};

inline Status RansacOptions::Check() const {
  auto violated = [](const char* field, double value, const char* rule) {
    std::ostringstream message;
    message << "Invalid RansacOptions. " << field << " = " << value
            << ". Violated constraint: " << rule;
    return InvalidArgumentError(message.str());
  };
  if (!(max_error > 0))
    return violated("max_error", max_error, "max_error > 0");
  if (!(min_inlier_ratio > 0 && min_inlier_ratio <= 1)) {
    return violated("min_inlier_ratio", min_inlier_ratio,
                    "0 < min_inlier_ratio <= 1");
  }
  if (!(confidence > 0 && confidence < 1)) {
    return violated("confidence", confidence, "0 < confidence < 1");
  }
  if (!(dyn_num_trials_multiplier >= 1)) {
    return violated("dyn_num_trials_multiplier", dyn_num_trials_multiplier,
                    "dyn_num_trials_multiplier >= 1");
  }
  if (min_num_trials < 0) {
    return violated("min_num_trials", min_num_trials, "min_num_trials >= 0");
  }
  if (max_num_trials < 1 || max_num_trials < min_num_trials) {
    return violated("max_num_trials", max_num_trials,
                    "max_num_trials >= max(1, min_num_trials)");
  }
  return Status::Ok();
}

}  // namespace rir
