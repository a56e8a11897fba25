#pragma once
// How instance association did, judged by the ground truth of the annotated
// images (simulator, datasets with labels), in the paper's terms (§4.4: "no
// merge, 10 polygons not associated"). Only for reports and diagnosis: the
// association itself never sees the ground truth.
//
// Each polygon group (one local id of one image) stands for the
// ground-truth object under most of its pixels (MajorityTruth).
//  - merged id: a global id whose polygons stand for two or more objects;
//  - unassociated polygon: a polygon alone in its global id although another
//    annotated polygon stands for the same object. Why it stayed alone,
//    from the co-occurrence counts association computed (PairCount), with
//    its best count against a polygon of the same object:
//      no_overlap        no annotated image shares a pixel of it with
//                        agreeing depth (no count at all),
//      below_min_pixels  the best count does not exceed the threshold,
//      seen_share        a count exceeds it, but is less than the seen
//                        share of what the other image sees of the polygon,
//      one_to_one        a count exceeds it, but in that image pair one of
//                        the two polygons was already paired (to a polygon
//                        with a larger count),
//      one_per_image     a pair was accepted, but joining it would have made
//                        two polygon groups of one image one object.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/runtime/node.h"
#include "engine/runtime/status.h"
#include "engine/vision/labels/annotation_types.h"

namespace rir::annotation {

// Per local id of `ids`, the ground-truth id under most of its pixels.
std::map<int32_t, int32_t> MajorityTruth(const cv::Mat& ids,
                                         const cv::Mat& truth);

// One annotated polygon as association numbered it.
struct TruthPolygon {
  ImageKey image;
  int32_t local = 0;
  std::string category;
  int32_t truth = 0;   // 0: no ground-truth object under it
  int64_t pixels = 0;  // of its raster in its image
};

// A co-occurrence count of two polygons (indices into the polygon list) of
// one image pair, as association computed it, with its threshold (the
// counts are pixels of the pair's second image) and whether it was
// accepted.
struct PairCount {
  int a = 0, b = 0;
  int64_t count = 0;
  double threshold_px = 0;
  bool accepted = false;
  bool below_seen_share = false;  // over the threshold, under the share
  bool refused = false;  // accepted by its image pair, refused by the union
};

struct TruthSummary {
  int64_t merged_ids = 0;
  int64_t unassociated = 0;
  int64_t no_overlap = 0, below_min_pixels = 0, seen_share = 0, one_to_one = 0,
          one_per_image = 0;
  // Accepted pairs whose two polygons stand for different objects.
  int64_t wrong_links = 0;
  // YAML map for a diagnosis report: `unassociated`, the list of the
  // unassociated polygons with their cause; `wrong_links`, the accepted
  // pairs that joined two objects, with their counts.
  std::string report_yaml;
};

// `global_of[i]` is the global id of polygons[i].
TruthSummary JudgeAssociation(const std::vector<TruthPolygon>& polygons,
                              const std::vector<int32_t>& global_of,
                              const std::vector<PairCount>& counts,
                              const std::vector<std::string>& camera_names);

// The summary as run counters truth_merged_ids, truth_wrong_links,
// truth_unassociated_polygons and truth_unassociated_{no_overlap,
// below_min_pixels,seen_share,one_to_one,one_per_image}.
void AddTruthCounters(const TruthSummary& summary, NodeContext& ctx);

}  // namespace rir::annotation
