#include "engine/vision/place/locate_object.h"

#include <algorithm>

namespace rir {

PairwiseOptions LocateObjectDefaults() {
  PairwiseOptions o;
  o.ransac.max_error = 0.015;
  o.min_inliers = 12;
  o.min_inlier_ratio = 0.3;
  o.max_rmse_m = 0.015;
  o.min_spread_m = 0.02;
  return o;
}

std::optional<ObjectSighting> LocateKnownObject(
    const ObjectLibrary& library, const std::vector<int32_t>& candidates,
    const LiftedFeatures& features, const cv::Mat& mask,
    const Rigid3d& world_from_camera, const PairwiseOptions& options) {
  std::vector<int> rows;
  for (size_t i = 0; i < features.keypoints.size(); ++i) {
    const cv::Point p(cvRound(features.keypoints[i].pt.x),
                      cvRound(features.keypoints[i].pt.y));
    if (p.x >= 0 && p.y >= 0 && p.x < mask.cols && p.y < mask.rows &&
        mask.at<uint8_t>(p) != 0) {
      rows.push_back(static_cast<int>(i));
    }
  }
  if (rows.size() < static_cast<size_t>(options.min_inliers)) {
    return std::nullopt;
  }
  cv::Mat query(static_cast<int>(rows.size()), features.descriptors.cols,
                features.descriptors.type());
  std::vector<Eigen::Vector3d> world(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    features.descriptors.row(rows[k]).copyTo(query.row(static_cast<int>(k)));
    world[k] = world_from_camera *
               features.points_camera[static_cast<size_t>(rows[k])];
  }
  const cv::Mat query_f = DescriptorsAsFloat(query);

  std::vector<ObjectSighting> best;  // per candidate object that aligned
  for (int32_t id : candidates) {
    const ObjectModel* model = library.Find(id);
    if (model == nullptr) continue;
    std::optional<ObjectSighting> mine;
    for (size_t c = 0; c < model->clusters.size(); ++c) {
      const ObjectCluster& cluster = model->clusters[c];
      if (cluster.descriptors.rows < options.min_inliers) continue;
      StatusOr<std::vector<cv::DMatch>> matches = MatchDescriptors(
          query_f, DescriptorsAsFloat(cluster.descriptors), MatchOptions{});
      if (!matches.ok() ||
          matches->size() < static_cast<size_t>(options.min_inliers)) {
        continue;
      }
      std::vector<Eigen::Vector3d> now, there;
      for (const cv::DMatch& m : *matches) {
        now.push_back(world[static_cast<size_t>(m.queryIdx)]);
        there.push_back(
            cluster.points[static_cast<size_t>(m.trainIdx)].cast<double>());
      }
      const PairwiseAlignment a = AlignCorrespondences(now, there, options);
      if (!a.success || (mine && a.num_inliers() <= mine->inliers)) continue;
      ObjectSighting s;
      s.id = id;
      s.cluster = static_cast<int>(c);
      s.matches = static_cast<int>(matches->size());
      s.inliers = a.num_inliers();
      s.rmse_m = a.rmse_m;
      // a_from_b = world-now_from_cluster.
      s.now_from_training = a.a_from_b * cluster.world_from_cluster.Inverse();
      const Rigid3d box_now =
          s.now_from_training * model->box.world_from_object;
      s.moved_m =
          (box_now.translation - model->box.world_from_object.translation)
              .norm();
      s.turned_deg = RotationDistanceDeg(box_now, model->box.world_from_object);
      mine = s;
    }
    if (mine) best.push_back(*mine);
  }
  if (best.empty()) return std::nullopt;
  const auto most =
      std::max_element(best.begin(), best.end(),
                       [](const ObjectSighting& a, const ObjectSighting& b) {
                         return a.inliers < b.inliers;
                       });
  ObjectSighting chosen = *most;
  const ObjectModel* winner = library.Find(most->id);
  for (const ObjectSighting& s : best) {
    const bool twin = std::binary_search(winner->look_alikes.begin(),
                                         winner->look_alikes.end(), s.id);
    if (twin && s.inliers >= kLookAlikeShare * most->inliers &&
        s.moved_m < chosen.moved_m) {
      chosen = s;
    }
  }
  return chosen;
}

void MoveObjectModel(const Rigid3d& now_from_training, ObjectModel* model) {
  for (ObjectCluster& c : model->clusters) {
    c.world_from_cluster = now_from_training * c.world_from_cluster;
  }
  model->box.world_from_object =
      now_from_training * model->box.world_from_object;
}

}  // namespace rir
