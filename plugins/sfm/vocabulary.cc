#include "plugins/sfm/vocabulary.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <set>

namespace rir::sfm {

double BowScore(const BowVector& a, const BowVector& b) {
  double s = 0;
  auto ia = a.begin();
  auto ib = b.begin();
  while (ia != a.end() && ib != b.end()) {
    if (ia->first < ib->first) {
      ++ia;
    } else if (ib->first < ia->first) {
      ++ib;
    } else {
      s += static_cast<double>(ia->second) * ib->second;
      ++ia;
      ++ib;
    }
  }
  return s;
}

StatusOr<Vocabulary> Vocabulary::Train(const std::vector<cv::Mat>& images,
                                       int num_words,
                                       int max_training_descriptors,
                                       uint64_t seed) {
  if (num_words < 2) {
    return InvalidArgumentError(
        "Vocabulary: num_words = " + std::to_string(num_words) +
        " violates num_words >= 2");
  }
  int total = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    const cv::Mat& d = images[i];
    if (d.empty()) continue;
    if (d.type() != CV_32F || d.cols != 128) {
      return InvalidArgumentError("Vocabulary: descriptors of image " +
                                  std::to_string(i) +
                                  " are not CV_32F x 128 (SIFT)");
    }
    total += d.rows;
  }
  if (total < num_words) {
    return InvalidArgumentError(
        "Vocabulary: " + std::to_string(total) +
        " descriptors in all images, fewer than num_words " +
        std::to_string(num_words));
  }
  // Every k-th descriptor, so that long sequences train in bounded time.
  const int step = std::max(1, total / std::max(1, max_training_descriptors));
  cv::Mat samples;
  int k = 0;
  for (const cv::Mat& d : images) {
    for (int r = 0; r < d.rows; ++r, ++k) {
      if (k % step == 0) samples.push_back(d.row(r));
    }
  }
  cv::theRNG().state = seed;
  cv::Mat labels;
  Vocabulary vocabulary;
  cv::kmeans(samples, num_words, labels,
             cv::TermCriteria(
                 cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 15, 1e-3),
             1, cv::KMEANS_PP_CENTERS, vocabulary.centers_);
  // Document frequency over the images.
  std::vector<int> df(num_words, 0);
  int documents = 0;
  for (const cv::Mat& d : images) {
    if (d.empty()) continue;
    ++documents;
    const std::vector<int> words = vocabulary.Assign(d);
    for (int w : std::set<int>(words.begin(), words.end())) ++df[w];
  }
  vocabulary.idf_.resize(num_words);
  for (int w = 0; w < num_words; ++w) {
    vocabulary.idf_[w] =
        static_cast<float>(std::log((documents + 1.0) / (df[w] + 1.0)));
  }
  return vocabulary;
}

std::vector<int> Vocabulary::Assign(const cv::Mat& descriptors) const {
  std::vector<cv::DMatch> nearest;
  cv::BFMatcher matcher(cv::NORM_L2);
  matcher.match(descriptors, centers_, nearest);
  std::vector<int> words;
  words.reserve(nearest.size());
  for (const cv::DMatch& m : nearest) words.push_back(m.trainIdx);
  return words;
}

BowVector Vocabulary::Transform(const cv::Mat& descriptors) const {
  BowVector v;
  if (descriptors.empty()) return v;
  for (int w : Assign(descriptors)) v[w] += 1.0f;
  double norm = 0;
  for (auto& [w, x] : v) {
    x = x / descriptors.rows * idf_[w];
    norm += static_cast<double>(x) * x;
  }
  norm = std::sqrt(norm);
  if (norm > 0) {
    for (auto& [w, x] : v) x = static_cast<float>(x / norm);
  }
  return v;
}

}  // namespace rir::sfm
