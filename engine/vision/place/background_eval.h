#pragma once
// The background model measured on a dataset with ground truth: built from
// its frames at their true poses (true labels standing in for propagated
// ones), rendered into other frames at their true poses and compared with
// the measured depth. Shared by plugins/background/background_measure
// (the README's figures) and the real-data tests, so both measure the same
// thing.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/place/background_model.h"
#include "engine/vision/place/background_render.h"

namespace rir {

struct BackgroundBuildStats {
  int64_t images = 0;          // inserted
  int64_t without_labels = 0;  // skipped: labels asked for, none there
  double cpu_s = 0;            // process CPU time of the build (both threads)
};

// Builds from every frame of `train` with a ground-truth pose. With
// `use_labels` each image's true label map is taken (an image without one
// is skipped and counted); a dataset without an instance table (APC) has
// every labelled pixel taken as one movable object. Without `use_labels`
// every pixel is structure. `progress` (may be null) is called every 100
// frames with the frames done.
StatusOr<BackgroundModel> BuildBackgroundFromDataset(
    const DatasetReader& train, const BackgroundOptions& options,
    bool use_labels, const std::string& made_by, BackgroundBuildStats* stats,
    void (*progress)(int64_t done, int64_t total) = nullptr);

// Test pixels with valid depth (not nearer than min_depth_m) showing
// structure: with labels, an unmovable instance of the test set's table,
// or label 0 when `unlabelled_is_structure`; without labels every pixel.
struct RenderAgreement {
  int64_t structure = 0;    // pixels compared
  int64_t agree = 0;        // rendered depth within the tolerance
  int64_t holes = 0;        // nothing rendered
  int64_t nearer = 0;       // rendered nearer than measured
  int64_t nearer_same = 0;  // ... by a leaf of the pixel's true instance
  int64_t nearer_far = 0;   // ... by more than 6 cm
  // With labels, of the pixels whose depth agrees: the rendered instance
  // is the true one, another instance, or none (0).
  int64_t label_same = 0;
  int64_t label_other = 0;
  int64_t label_none = 0;
  std::vector<double> render_ms;  // thread CPU per view, ascending
  double Share(int64_t n) const {
    return structure > 0 ? static_cast<double>(n) / structure : 0.0;
  }
};

StatusOr<RenderAgreement> MeasureRenderAgreement(
    const BackgroundModel& model, const DatasetReader& test,
    const BackgroundRenderOptions& render_options, bool use_labels,
    bool unlabelled_is_structure, double min_depth_m, double tol_m);

}  // namespace rir
