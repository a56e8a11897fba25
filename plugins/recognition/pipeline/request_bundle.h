#pragma once
// The annotation requests of a test run as a task bundle (paper §5.3 end;
// the format of `rir annotate export`, docs/annotator.md), so that
// `rir annotate serve DIR` opens them and `rir place fold` folds the
// answers back into the place.
//
// One task per requesting view (a camera of a frame with a large
// unexplained region). Its LabelMe JSON comes pre-filled with each region's
// outline as a polygon labelled kUnansweredLabel, one instance (group_id) per
// region: the annotator relabels it with the category (or redraws it), and
// may label anything else the run got wrong. A polygon still labelled
// kUnansweredLabel is no answer. An annotation file that already exists (an
// answer to an earlier run of the same folder) is kept, never replaced.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/io/annotation_bundle.h"
#include "plugins/recognition/pipeline/unexplained_regions.h"

namespace rir::recognition {

struct RequestView {
  std::string camera;  // rig name
  int64_t tick = 0;
  cv::Mat color;                           // CV_8UC3
  std::vector<UnexplainedRegion> regions;  // of this view
};

// Writes DIR/tasks.json, categories.txt and tasks/<camera>_<tick>.{png,json}
// for `views` (nothing when it is empty). `source` is the test sequence
// (absolute path recorded in tasks.json), `cameras` the rig's names.
Status WriteRequestBundle(const std::string& dir, const std::string& source,
                          const std::vector<std::string>& cameras,
                          const std::vector<std::string>& categories,
                          const std::vector<RequestView>& views);

}  // namespace rir::recognition
