#include "engine/vision/features/vocabulary.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>
#include <set>

namespace rir {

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

double BowScore(const BowMatrix& m, int i, int j) {
  const float* a = m.Row(i);
  const float* b = m.Row(j);
  double s = 0;
  for (int w = 0; w < m.words; ++w) {
    if (a[w] != 0 && b[w] != 0) s += static_cast<double>(a[w]) * b[w];
  }
  return s;
}

namespace {

Status CheckDescriptors(const cv::Mat& d, size_t image) {
  if (d.empty()) return Status::Ok();
  if ((d.type() != CV_32F && d.type() != CV_8U) || d.cols != 128) {
    return InvalidArgumentError("Vocabulary: descriptors of image " +
                                std::to_string(image) +
                                " are not CV_8U or CV_32F x 128 (SIFT)");
  }
  return Status::Ok();
}

}  // namespace

StatusOr<Vocabulary> Vocabulary::Train(const std::vector<cv::Mat>& images,
                                       int num_words,
                                       int max_training_descriptors,
                                       uint64_t seed,
                                       std::vector<BowVector>* bow) {
  if (num_words < 2) {
    return InvalidArgumentError(
        "Vocabulary: num_words = " + std::to_string(num_words) +
        " violates num_words >= 2");
  }
  std::vector<int> rows;
  for (size_t i = 0; i < images.size(); ++i) {
    RIR_RETURN_IF_ERROR(CheckDescriptors(images[i], i));
    rows.push_back(images[i].rows);
  }
  return Train(
      rows, [&](int i) -> StatusOr<cv::Mat> { return images[i]; }, num_words,
      max_training_descriptors, seed, bow);
}

StatusOr<Vocabulary> Vocabulary::Train(
    const std::vector<int>& rows_per_image, const DescriptorSource& source,
    int num_words, int max_training_descriptors, uint64_t seed,
    std::vector<BowVector>* bow, BowMatrix* dense) {
  if (num_words < 2) {
    return InvalidArgumentError(
        "Vocabulary: num_words = " + std::to_string(num_words) +
        " violates num_words >= 2");
  }
  const int num_images = static_cast<int>(rows_per_image.size());
  int64_t total = 0;
  for (int r : rows_per_image) total += r;
  if (total < num_words) {
    return InvalidArgumentError(
        "Vocabulary: " + std::to_string(total) +
        " descriptors in all images, fewer than num_words " +
        std::to_string(num_words));
  }
  auto fetch = [&](int i) -> StatusOr<cv::Mat> {
    StatusOr<cv::Mat> d = source(i);
    if (!d.ok()) {
      return d.status().WithContext("Vocabulary: image " + std::to_string(i));
    }
    RIR_RETURN_IF_ERROR(CheckDescriptors(*d, i));
    if (d->rows != rows_per_image[i]) {
      return InvalidArgumentError("Vocabulary: image " + std::to_string(i) +
                                  " has " + std::to_string(d->rows) +
                                  " descriptors, announced " +
                                  std::to_string(rows_per_image[i]));
    }
    return d;
  };
  // An even subsample of at most max_training_descriptors, so that long
  // sequences train in bounded time (k-means costs samples x words).
  const double keep =
      std::min(1.0, static_cast<double>(max_training_descriptors) / total);
  // cv::kmeans needs CV_32F; CV_8U rows convert exactly (integers 0..255).
  cv::Mat samples(0, 128, CV_32F);
  cv::Mat row_f;
  int64_t k = 0;
  for (int i = 0; i < num_images; ++i) {
    const int64_t n = rows_per_image[i];
    // Is any of this image's rows sampled? Only then is it fetched.
    if (n == 0 || std::floor((k + n) * keep) == std::floor(k * keep)) {
      k += n;
      continue;
    }
    RIR_ASSIGN_OR_RETURN(cv::Mat d, fetch(i));
    for (int r = 0; r < d.rows; ++r, ++k) {
      if (std::floor((k + 1) * keep) > std::floor(k * keep)) {
        d.row(r).convertTo(row_f, CV_32F);
        samples.push_back(row_f);
      }
    }
  }
  cv::theRNG().state = seed;
  cv::Mat labels;
  Vocabulary vocabulary;
  cv::kmeans(samples, num_words, labels,
             cv::TermCriteria(
                 cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 10, 1e-3),
             1, cv::KMEANS_PP_CENTERS, vocabulary.centers_);
  // Words of every image (in parallel: this is the costly part for long
  // sequences), then document frequency and the tf-idf vectors. Words are
  // 4 B per keypoint, descriptors 128 B: only the words are kept.
  std::vector<std::vector<int>> words(num_images);
  std::vector<Status> errors(num_images);
  cv::parallel_for_(cv::Range(0, num_images), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      if (rows_per_image[i] == 0) continue;
      StatusOr<cv::Mat> d = fetch(i);
      if (!d.ok()) {
        errors[i] = d.status();
        continue;
      }
      words[i] = vocabulary.Assign(*d);
    }
  });
  for (const Status& s : errors) RIR_RETURN_IF_ERROR(s);
  std::vector<int> df(num_words, 0);
  int documents = 0;
  for (int i = 0; i < num_images; ++i) {
    if (rows_per_image[i] == 0) continue;
    ++documents;
    for (int w : std::set<int>(words[i].begin(), words[i].end())) ++df[w];
  }
  vocabulary.idf_.resize(num_words);
  for (int w = 0; w < num_words; ++w) {
    vocabulary.idf_[w] =
        static_cast<float>(std::log((documents + 1.0) / (df[w] + 1.0)));
  }
  if (bow != nullptr) {
    bow->assign(num_images, BowVector());
    for (int i = 0; i < num_images; ++i) {
      (*bow)[i] = vocabulary.FromWords(words[i]);
    }
  }
  if (dense != nullptr) {
    dense->images = num_images;
    dense->words = num_words;
    dense->values.assign(static_cast<size_t>(num_images) * num_words, 0.0f);
    for (int i = 0; i < num_images; ++i) {
      vocabulary.FromWordsDense(
          words[i], dense->values.data() + static_cast<size_t>(i) * num_words);
    }
  }
  return vocabulary;
}

std::vector<int> Vocabulary::Assign(const cv::Mat& descriptors) const {
  // The centres are float means; CV_8U descriptors are converted exactly.
  cv::Mat query = descriptors;
  if (query.type() != CV_32F) descriptors.convertTo(query, CV_32F);
  std::vector<cv::DMatch> nearest;
  cv::BFMatcher matcher(cv::NORM_L2);
  matcher.match(query, centers_, nearest);
  std::vector<int> words;
  words.reserve(nearest.size());
  for (const cv::DMatch& m : nearest) words.push_back(m.trainIdx);
  return words;
}

BowVector Vocabulary::Transform(const cv::Mat& descriptors) const {
  if (descriptors.empty()) return BowVector();
  return FromWords(Assign(descriptors));
}

BowVector Vocabulary::FromWords(const std::vector<int>& words) const {
  BowVector v;
  if (words.empty()) return v;
  for (int w : words) v[w] += 1.0f;
  double norm = 0;
  for (auto& [w, x] : v) {
    x = x / words.size() * idf_[w];
    norm += static_cast<double>(x) * x;
  }
  norm = std::sqrt(norm);
  if (norm > 0) {
    for (auto& [w, x] : v) x = static_cast<float>(x / norm);
  }
  return v;
}

void Vocabulary::FromWordsDense(const std::vector<int>& words,
                                float* row) const {
  // The arithmetic of FromWords, word by word in the same order, so that
  // the values are bit-identical.
  const int n = num_words();
  std::fill(row, row + n, 0.0f);
  if (words.empty()) return;
  for (int w : words) row[w] += 1.0f;
  double norm = 0;
  for (int w = 0; w < n; ++w) {
    if (row[w] == 0) continue;
    row[w] = row[w] / words.size() * idf_[w];
    norm += static_cast<double>(row[w]) * row[w];
  }
  norm = std::sqrt(norm);
  if (norm > 0) {
    for (int w = 0; w < n; ++w) row[w] = static_cast<float>(row[w] / norm);
  }
}

}  // namespace rir
