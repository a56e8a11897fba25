#include "plugins/annotation/association_truth.h"

#include <yaml-cpp/yaml.h>

#include <set>

namespace rir::annotation {

std::map<int32_t, int32_t> MajorityTruth(const cv::Mat& ids,
                                         const cv::Mat& truth) {
  std::map<int32_t, std::map<int32_t, int64_t>> votes;
  for (int r = 0; r < ids.rows; ++r) {
    const int32_t* l = ids.ptr<int32_t>(r);
    const int32_t* t = truth.ptr<int32_t>(r);
    for (int c = 0; c < ids.cols; ++c) {
      if (l[c] != 0) ++votes[l[c]][t[c]];
    }
  }
  std::map<int32_t, int32_t> out;
  for (const auto& [local, by_truth] : votes) {
    int64_t best = -1;
    for (const auto& [t, n] : by_truth) {
      if (n > best) best = n, out[local] = t;
    }
  }
  return out;
}

TruthSummary JudgeAssociation(const std::vector<TruthPolygon>& polygons,
                              const std::vector<int32_t>& global_of,
                              const std::vector<PairCount>& counts,
                              const std::vector<std::string>& camera_names) {
  TruthSummary out;
  std::map<int32_t, std::set<int32_t>> truths_of_global;
  std::map<int32_t, int> polygons_of_global, polygons_of_truth;
  for (size_t i = 0; i < polygons.size(); ++i) {
    truths_of_global[global_of[i]].insert(polygons[i].truth);
    ++polygons_of_global[global_of[i]];
    ++polygons_of_truth[polygons[i].truth];
  }
  for (const auto& [global, truths] : truths_of_global) {
    out.merged_ids += truths.size() > 1;
  }
  // Per polygon, its best count against a polygon of the same object.
  std::vector<const PairCount*> best(polygons.size(), nullptr);
  for (const PairCount& pc : counts) {
    if (polygons[pc.a].truth != polygons[pc.b].truth) continue;
    for (int i : {pc.a, pc.b}) {
      if (best[i] == nullptr || pc.count > best[i]->count) best[i] = &pc;
    }
  }
  YAML::Emitter yaml;
  yaml << YAML::BeginMap << YAML::Key << "unassociated" << YAML::Value
       << YAML::BeginSeq;
  for (size_t i = 0; i < polygons.size(); ++i) {
    const TruthPolygon& p = polygons[i];
    if (polygons_of_global[global_of[i]] != 1 || p.truth == 0 ||
        polygons_of_truth[p.truth] < 2) {
      continue;
    }
    ++out.unassociated;
    const PairCount* b = best[i];
    const char* reason = "no_overlap";
    if (b == nullptr) {
      ++out.no_overlap;
    } else if (b->count <= b->threshold_px) {
      reason = "below_min_pixels";
      ++out.below_min_pixels;
    } else if (b->below_seen_share) {
      reason = "seen_share";
      ++out.seen_share;
    } else if (b->refused) {
      reason = "one_per_image";
      ++out.one_per_image;
    } else {
      reason = "one_to_one";
      ++out.one_to_one;
    }
    yaml << YAML::BeginMap;
    yaml << YAML::Key << "image" << YAML::Value
         << ImageKeyName(p.image, camera_names);
    yaml << YAML::Key << "local_id" << YAML::Value << p.local;
    yaml << YAML::Key << "category" << YAML::Value << p.category;
    yaml << YAML::Key << "truth_id" << YAML::Value << p.truth;
    yaml << YAML::Key << "pixels" << YAML::Value << p.pixels;
    yaml << YAML::Key << "reason" << YAML::Value << reason;
    if (b != nullptr) {
      const TruthPolygon& other =
          polygons[b->a == static_cast<int>(i) ? b->b : b->a];
      yaml << YAML::Key << "best_count" << YAML::Value << b->count;
      yaml << YAML::Key << "threshold_px" << YAML::Value << b->threshold_px;
      yaml << YAML::Key << "with" << YAML::Value
           << ImageKeyName(other.image, camera_names);
      yaml << YAML::Key << "with_pixels" << YAML::Value << other.pixels;
    }
    yaml << YAML::EndMap;
  }
  yaml << YAML::EndSeq;
  // The accepted pairs that joined two objects: each merge is made of them.
  yaml << YAML::Key << "wrong_links" << YAML::Value << YAML::BeginSeq;
  for (const PairCount& pc : counts) {
    const TruthPolygon& a = polygons[pc.a];
    const TruthPolygon& b = polygons[pc.b];
    if (!pc.accepted || a.truth == b.truth) continue;
    ++out.wrong_links;
    yaml << YAML::Flow << YAML::BeginMap;
    yaml << YAML::Key << "a" << YAML::Value
         << ImageKeyName(a.image, camera_names);
    yaml << YAML::Key << "a_local_id" << YAML::Value << a.local;
    yaml << YAML::Key << "a_truth_id" << YAML::Value << a.truth;
    yaml << YAML::Key << "a_pixels" << YAML::Value << a.pixels;
    yaml << YAML::Key << "b" << YAML::Value
         << ImageKeyName(b.image, camera_names);
    yaml << YAML::Key << "b_local_id" << YAML::Value << b.local;
    yaml << YAML::Key << "b_truth_id" << YAML::Value << b.truth;
    yaml << YAML::Key << "b_pixels" << YAML::Value << b.pixels;
    yaml << YAML::Key << "category" << YAML::Value << a.category;
    yaml << YAML::Key << "count" << YAML::Value << pc.count;
    yaml << YAML::Key << "threshold_px" << YAML::Value << pc.threshold_px;
    yaml << YAML::EndMap;
  }
  yaml << YAML::EndSeq << YAML::EndMap;
  out.report_yaml = std::string(yaml.c_str()) + "\n";
  return out;
}

void AddTruthCounters(const TruthSummary& s, NodeContext& ctx) {
  ctx.AddCounter("truth_merged_ids", static_cast<double>(s.merged_ids));
  ctx.AddCounter("truth_wrong_links", static_cast<double>(s.wrong_links));
  ctx.AddCounter("truth_unassociated_polygons",
                 static_cast<double>(s.unassociated));
  ctx.AddCounter("truth_unassociated_no_overlap",
                 static_cast<double>(s.no_overlap));
  ctx.AddCounter("truth_unassociated_below_min_pixels",
                 static_cast<double>(s.below_min_pixels));
  ctx.AddCounter("truth_unassociated_seen_share",
                 static_cast<double>(s.seen_share));
  ctx.AddCounter("truth_unassociated_one_to_one",
                 static_cast<double>(s.one_to_one));
  ctx.AddCounter("truth_unassociated_one_per_image",
                 static_cast<double>(s.one_per_image));
}

}  // namespace rir::annotation
