// The background model on real RGB-D data ($RIR_DATA_DIR, i.e.
// ../shared/data/real): built from one half of the frames with their
// ground-truth poses and rendered into the other half, the rendered depth
// agrees with the measured depth on the structure. The thresholds sit a
// few points under what the model reaches (APC 87.7 %, 7-Scenes 94.6 %,
// see README.md "Measured"): a wrong pose direction, depth unit or
// renderer drops them to a few percent.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "engine/vision/io/dataset.h"
#include "engine/vision/place/background_eval.h"

namespace rir {
namespace {

std::string DataPath(const std::string& sub) {
  const char* dir = std::getenv("RIR_DATA_DIR");
  return dir ? std::string(dir) + "/" + sub : "";
}

#define REQUIRE_DATA(path)                                                \
  if ((path).empty() || !std::filesystem::exists(path)) {                 \
    GTEST_SKIP() << "skipped: real data not found (set RIR_DATA_DIR to "  \
                    "shared/data/real; looked for '"                      \
                 << (path) << "')";                                       \
  }

// Builds from the even frames of `path` and renders into the odd ones
// (background_eval.h, as background_measure measures it): the share of
// structure pixels whose rendered depth is within `tol_m`.
double RenderAgreementOf(const std::string& path,
                         const BackgroundOptions& model, bool use_labels,
                         double tol_m) {
  DatasetOptions train;
  train.stride = 2;
  train.labels = use_labels;
  StatusOr<std::unique_ptr<DatasetReader>> reader = OpenDataset(path, train);
  EXPECT_TRUE(reader.ok()) << reader.status().ToString();
  if (!reader.ok()) return 0;
  StatusOr<BackgroundModel> built = BuildBackgroundFromDataset(
      **reader, model, use_labels, "real_data_test", nullptr);
  EXPECT_TRUE(built.ok()) << built.status().ToString();
  if (!built.ok()) return 0;
  DatasetOptions test = train;
  test.first = 1;
  StatusOr<std::unique_ptr<DatasetReader>> held_out = OpenDataset(path, test);
  EXPECT_TRUE(held_out.ok()) << held_out.status().ToString();
  if (!held_out.ok()) return 0;
  StatusOr<RenderAgreement> r = MeasureRenderAgreement(
      *built, **held_out, BackgroundRenderOptions{}, use_labels,
      model.unlabelled_is_structure, model.min_depth_m, tol_m);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  if (!r.ok()) return 0;
  EXPECT_GT(r->structure, 0);
  return r->Share(r->agree);
}

TEST(BackgroundRealData, ApcShelfRendersIntoHeldOutViews) {
  const std::string path = DataPath("apc2016-shelf-scene0000/scene-0000");
  REQUIRE_DATA(path);
  BackgroundOptions model;
  model.resolution_m = 0.005;  // a shelf bin, not a room
  model.max_range_m = 2.0;
  model.min_depth_m = 0.25;    // the gripper in view
  model.unlabelled_is_structure = true;  // label 0 is the shelf
  const double agree = RenderAgreementOf(path, model, true, 0.03);
  std::cout << "APC: rendered depth within 3 cm on " << 100 * agree
            << " % of the shelf pixels of the held-out views\n";
  EXPECT_GT(agree, 0.84);
}

TEST(BackgroundRealData, SevenScenesRendersIntoHeldOutFrames) {
  const std::string path = DataPath("7scenes-redkitchen-a");
  REQUIRE_DATA(path);
  BackgroundOptions model;  // room defaults: 2 cm, every 2nd pixel
  const double agree = RenderAgreementOf(path, model, false, 0.03);
  std::cout << "7-Scenes: rendered depth within 3 cm on " << 100 * agree
            << " % of the pixels of the held-out frames\n";
  EXPECT_GT(agree, 0.89);
}

}  // namespace
}  // namespace rir
