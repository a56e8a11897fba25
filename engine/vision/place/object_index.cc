// ObjectDescriptorIndex (object_library.h): cv::flann randomised KD-tree
// forest over the descriptors of every cluster of a library.

#include <opencv2/flann.hpp>

#include "engine/vision/place/object_library.h"

namespace rir {

struct ObjectDescriptorIndex::Impl {
  cv::Mat data;  // rows = entries_, CV_32F; the flann index refers to it
  cv::flann::Index index;
  int checks = 64;
};

ObjectDescriptorIndex::ObjectDescriptorIndex() = default;
ObjectDescriptorIndex::~ObjectDescriptorIndex() = default;
ObjectDescriptorIndex::ObjectDescriptorIndex(ObjectDescriptorIndex&&) noexcept =
    default;
ObjectDescriptorIndex& ObjectDescriptorIndex::operator=(
    ObjectDescriptorIndex&&) noexcept = default;

StatusOr<ObjectDescriptorIndex> ObjectDescriptorIndex::Build(
    const ObjectLibrary& library, Options options) {
  if (options.trees < 1 || options.checks < 1) {
    return InvalidArgumentError(
        "ObjectDescriptorIndex: trees and checks must be >= 1");
  }
  ObjectDescriptorIndex out;
  out.impl_ = std::make_unique<Impl>();
  out.impl_->checks = options.checks;
  std::vector<cv::Mat> blocks;
  for (int o = 0; o < static_cast<int>(library.objects.size()); ++o) {
    const ObjectModel& object = library.objects[o];
    for (int c = 0; c < static_cast<int>(object.clusters.size()); ++c) {
      const ObjectCluster& cluster = object.clusters[c];
      if (cluster.descriptors.rows != cluster.num_points() ||
          (cluster.num_points() > 0 && (cluster.descriptors.cols != 128 ||
                                        cluster.descriptors.type() != CV_32F))) {
        return InvalidArgumentError(
            "ObjectDescriptorIndex: object " + std::to_string(object.id) +
            " cluster " + std::to_string(c) +
            ": descriptors are not one CV_32F row of 128 per point");
      }
      for (int p = 0; p < cluster.num_points(); ++p) {
        out.entries_.push_back({o, c, p});
      }
      if (cluster.num_points() > 0) blocks.push_back(cluster.descriptors);
    }
  }
  if (out.entries_.empty()) return out;
  cv::vconcat(blocks, out.impl_->data);
  out.impl_->index.build(out.impl_->data,
                         cv::flann::KDTreeIndexParams(options.trees),
                         cvflann::FLANN_DIST_L2);
  return out;
}

StatusOr<std::vector<std::vector<ObjectDescriptorIndex::Match>>>
ObjectDescriptorIndex::Query(const cv::Mat& queries, int k) const {
  if (queries.empty()) return std::vector<std::vector<Match>>{};
  if (queries.cols != 128 ||
      (queries.type() != CV_32F && queries.type() != CV_8U)) {
    return InvalidArgumentError(
        "ObjectDescriptorIndex::Query: queries must be N x 128 CV_32F or "
        "CV_8U");
  }
  if (k < 1) return InvalidArgumentError("ObjectDescriptorIndex::Query: k < 1");
  std::vector<std::vector<Match>> result(queries.rows);
  if (entries_.empty()) return result;
  const int kk = std::min(k, size());
  cv::Mat q;
  queries.convertTo(q, CV_32F);
  cv::Mat indices(q.rows, kk, CV_32S), dists(q.rows, kk, CV_32F);
  impl_->index.knnSearch(q, indices, dists, kk,
                         cv::flann::SearchParams(impl_->checks));
  for (int i = 0; i < q.rows; ++i) {
    for (int j = 0; j < kk; ++j) {
      const int row = indices.at<int>(i, j);
      if (row < 0 || row >= size()) continue;
      // FLANN's L2 reports squared distances.
      result[i].push_back(
          {entries_[row], std::sqrt(std::max(0.f, dists.at<float>(i, j)))});
    }
  }
  return result;
}

}  // namespace rir
