#include "engine/vision/features/loop_search.h"

#include <Eigen/Core>
#include <algorithm>
#include <functional>
#include <opencv2/core/utility.hpp>
#include <queue>
#include <string>

namespace rir {
namespace {

using RowMatrix =
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Status CheckInputs(const BowMatrix& bow, const LoopSearchOptions& o) {
  auto bad = [](const std::string& what) {
    return InvalidArgumentError("FindLoopCandidates: " + what);
  };
  if (o.num_cameras < 1) return bad("num_cameras must be >= 1");
  if (o.candidates_per_image < 0) return bad("candidates_per_image < 0");
  if (o.block_images < 1) return bad("block_images must be >= 1");
  if (bow.images < 0 || bow.words < 0 ||
      bow.values.size() != static_cast<size_t>(bow.images) * bow.words) {
    return bad("matrix of " + std::to_string(bow.images) + " x " +
               std::to_string(bow.words) + " has " +
               std::to_string(bow.values.size()) + " values");
  }
  return Status::Ok();
}

bool Eligible(int a, int b, const LoopSearchOptions& o) {
  const int fa = a / o.num_cameras, fb = b / o.num_cameras;
  if (fa == fb) return false;
  return a % o.num_cameras != b % o.num_cameras || fb - fa >= o.min_frame_gap;
}

// Best first; the old scorer's partial_sort compared scores only, so ties
// (exactly equal double sums: rare) are broken by the earlier image here.
bool Better(const LoopCandidate& x, const LoopCandidate& y) {
  return x.score != y.score ? x.score > y.score : x.image_a < y.image_a;
}

}  // namespace

StatusOr<std::vector<LoopCandidate>> FindLoopCandidates(
    const BowMatrix& bow, const LoopSearchOptions& o) {
  RIR_RETURN_IF_ERROR(CheckInputs(bow, o));
  const int n = bow.images;
  const int k = o.candidates_per_image;
  if (n == 0 || k == 0 || bow.words == 0) return std::vector<LoopCandidate>();
  const size_t shortlist = static_cast<size_t>(k) + 8;
  // Float rounding of a 500-term dot product of unit vectors is ~1e-6.
  const float min_float = static_cast<float>(o.min_score - 1e-4);
  const Eigen::Map<const RowMatrix> all(bow.values.data(), n, bow.words);
  // Per image b, a min-heap of (float score, a) of its best so far.
  using Entry = std::pair<float, int>;
  std::vector<std::vector<Entry>> best(n);
  const int block = o.block_images;
  const int num_blocks = (n + block - 1) / block;
  cv::parallel_for_(
      cv::Range(0, num_blocks),
      [&](const cv::Range& range) {
        RowMatrix scores;
        for (int bi = range.start; bi < range.end; ++bi) {
          const int b0 = bi * block, b1 = std::min(n, b0 + block);
          for (int a0 = 0; a0 < b1; a0 += block) {
            const int a1 = std::min(b1, a0 + block);
            scores.noalias() = all.middleRows(b0, b1 - b0) *
                               all.middleRows(a0, a1 - a0).transpose();
            for (int b = b0; b < b1; ++b) {
              std::vector<Entry>& heap = best[b];
              const float* row = scores.row(b - b0).data();
              for (int a = a0; a < std::min(a1, b); ++a) {
                const float s = row[a - a0];
                if (s < min_float) continue;
                if (heap.size() == shortlist && s <= heap.front().first)
                  continue;
                if (!Eligible(a, b, o)) continue;
                heap.emplace_back(s, a);
                std::push_heap(heap.begin(), heap.end(), std::greater<>());
                if (heap.size() > shortlist) {
                  std::pop_heap(heap.begin(), heap.end(), std::greater<>());
                  heap.pop_back();
                }
              }
            }
          }
        }
      },
      o.num_threads);
  std::vector<LoopCandidate> out;
  std::vector<LoopCandidate> mine;
  for (int b = 0; b < n; ++b) {
    mine.clear();
    for (const Entry& e : best[b]) {
      const double s = BowScore(bow, e.second, b);
      if (s >= o.min_score) mine.push_back({e.second, b, s});
    }
    std::sort(mine.begin(), mine.end(), Better);
    if (mine.size() > static_cast<size_t>(k)) mine.resize(k);
    out.insert(out.end(), mine.begin(), mine.end());
    std::vector<Entry>().swap(best[b]);
  }
  return out;
}

std::vector<LoopCandidate> FindLoopCandidatesExhaustive(
    const BowMatrix& bow, const LoopSearchOptions& o) {
  std::vector<LoopCandidate> out;
  std::vector<LoopCandidate> mine;
  for (int b = 0; b < bow.images; ++b) {
    mine.clear();
    for (int a = 0; a < b; ++a) {
      if (!Eligible(a, b, o)) continue;
      const double s = BowScore(bow, a, b);
      if (s >= o.min_score) mine.push_back({a, b, s});
    }
    const size_t k =
        std::min<size_t>(mine.size(), std::max(0, o.candidates_per_image));
    std::partial_sort(mine.begin(), mine.begin() + k, mine.end(), Better);
    out.insert(out.end(), mine.begin(), mine.begin() + k);
  }
  return out;
}

}  // namespace rir
