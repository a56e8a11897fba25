#pragma once
// Folding humans' answers to a test run's annotation requests back into the
// place (paper §5.3 end: "the label mask is integrated to the object
// model"), so that later test runs recognise what was new without asking
// again. `rir place fold PLACE --run OUT` runs it.
//
// Inputs: the place directory, the test run's folder (labels/, frames.jsonl
// with the refined poses, instances.yaml) and its answered request bundle
// (OUT/requests by default; the tasks' LabelMe files as the web annotator,
// LabelMe, or annotation/SimulatedAnnotator leave them). For every answered
// view (a task with a polygon whose label is not kUnansweredLabel):
//  1. each answered instance (a group_id, or a polygon without one) is
//     rasterised; its category is the place's category it names
//     (CanonicalCategory). When the run's labels under it are mostly one
//     known instance of that category, the answer confirms that instance;
//     otherwise it is a new instance. New instances of one category whose
//     3D centroids (depth and the run's refined pose) lie within
//     kSameObjectM of each other, across views, are one object;
//     Before an answer of a movable category becomes new, the known
//     movable instances of that category are looked for in its region
//     (LocateKnownObject, locate_object.h): a moved object the run missed
//     is that instance again. A known instance found (so, or confirmed by
//     the run's labels) kMovedM or kMovedDeg away from its model's pose
//     has its model moved there (MoveObjectModel; the sighting with the
//     most inliers over all views);
//  2. the view's run labels are replaced by the answer where it has
//     polygons, and the answered instances' labels elsewhere in the view
//     are removed (the answer says where they are)
//     (OUT/labels/<camera>/<tick>.png rewritten, OUT/instances.yaml gains the
//     new instances);
//  3. the answered rig frame joins the keyframes (AppendKeyframes), its
//     label maps the folded ones: later runs warp the new objects' labels
//     like the rest of the place's;
//  4. the new instances join instances.yaml, and the object library gains
//     their models (ObjectLibraryBuilder over the answered views; an
//     object too small for a SIFT cluster gets no model and is found by
//     the keyframe warp alone);
//  5. place.yaml records the fold in made_by and the new counts.
// Frames the run flagged (pose not trusted) are not folded. Every file is
// written atomically; the keyframes folder is rebuilt beside the old one
// and moved into place.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/features/sift.h"

namespace rir {

struct FoldOptions {
  std::string place;     // place directory (place.yaml), updated in place
  std::string run;       // test run folder (recognition/WriteTestRun)
  std::string answers;   // request bundle; "" = RUN/requests
  std::string sequence;  // test sequence; "" = the bundle's source
  SiftOptions sift = TestPhaseSift();  // of the answered views
};

inline constexpr double kSameObjectM = 0.25;
// A known object found this far from its model's pose moved (the
// alignment itself is good to about 5 mm and 1 degree).
inline constexpr double kMovedM = 0.02, kMovedDeg = 3.0;

struct FoldResult {
  int tasks = 0;
  int answered_views = 0;  // with at least one answer polygon
  int unanswered_views = 0;
  int flagged_views = 0;  // not folded: the run flagged the frame
  int confirmed = 0;      // answered instances that were known
  int relocated = 0;  // of those: found in the region, unlabelled by the run
  std::vector<int32_t> moved_ids;  // known objects whose model moved
  std::vector<int32_t> new_ids;    // instances added to the place
  int keyframes_added = 0;
  int objects_added = 0;  // new models in the object library
};

StatusOr<FoldResult> FoldAnswers(const FoldOptions& options);

}  // namespace rir
