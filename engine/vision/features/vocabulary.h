#pragma once
// Bag of visual words for loop candidates (paper §4.3): a flat k-means
// vocabulary learned from the place's own SIFT descriptors, and tf-idf
// vectors per image compared by dot product (cosine similarity).

#include <cstdint>
#include <functional>
#include <map>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/runtime/status.h"

namespace rir {

// A sparse, L2-normalised tf-idf vector: word -> weight.
using BowVector = std::map<int, float>;

// Cosine similarity of two normalised vectors, in [0, 1].
double BowScore(const BowVector& a, const BowVector& b);

// The same tf-idf vectors as dense rows (images x words, row-major float):
// 2 KB per image at 500 words, against ~14 KB for a std::map of ~400 words,
// and the layout matrix products need (loop_search.h).
struct BowMatrix {
  int images = 0, words = 0;
  std::vector<float> values;  // images * words
  const float* Row(int image) const {
    return values.data() + static_cast<size_t>(image) * words;
  }
  bool empty() const { return images == 0; }
};
// BowScore of rows i and j, bit-identical to BowScore of the two sparse
// vectors (the same double sum over the common words, in word order).
double BowScore(const BowMatrix& m, int i, int j);

// Image i's descriptors, for training without holding all images (e.g.
// read from a FeatureStore). Called from several threads at once.
using DescriptorSource = std::function<StatusOr<cv::Mat>(int image)>;

class Vocabulary {
 public:
  // Learns `num_words` words by k-means++ (cv::kmeans) on at most
  // `max_training_descriptors` descriptors drawn evenly from all images, and
  // the inverse document frequency of every word over those images.
  // When `bow` is given it receives every image's tf-idf vector (as
  // Transform would give, without assigning the words twice).
  // Descriptors are CV_8U or CV_32F x 128 (SIFT; the words are CV_32F).
  // Errors: no descriptors, descriptors of another shape or type,
  // num_words < 2.
  static StatusOr<Vocabulary> Train(const std::vector<cv::Mat>& images,
                                    int num_words,
                                    int max_training_descriptors = 20000,
                                    uint64_t seed = 1,
                                    std::vector<BowVector>* bow = nullptr);
  // The same, streaming: `rows_per_image[i]` descriptors of image i are
  // fetched through `source` when needed (twice at most: the sample, then
  // the words), never all at once; `dense` (optional) receives the tf-idf
  // rows. Results equal Train on the same descriptors. A source error is
  // returned with the image index.
  static StatusOr<Vocabulary> Train(const std::vector<int>& rows_per_image,
                                    const DescriptorSource& source,
                                    int num_words, int max_training_descriptors,
                                    uint64_t seed, std::vector<BowVector>* bow,
                                    BowMatrix* dense = nullptr);

  int num_words() const { return centers_.rows; }
  // tf-idf vector of one image's descriptors (empty for no descriptors).
  BowVector Transform(const cv::Mat& descriptors) const;
  // tf-idf vector of an image whose descriptors are these words.
  BowVector FromWords(const std::vector<int>& words) const;
  // FromWords as a dense row of num_words() floats (zeros elsewhere).
  void FromWordsDense(const std::vector<int>& words, float* row) const;

 private:
  std::vector<int> Assign(const cv::Mat& descriptors) const;
  cv::Mat centers_;         // CV_32F, words x 128
  std::vector<float> idf_;  // per word
};

}  // namespace rir
