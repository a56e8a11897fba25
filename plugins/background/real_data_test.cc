// The background model on real RGB-D data ($RIR_DATA_DIR, i.e.
// ../shared/data/real): built from one half of the frames with their
// ground-truth poses and rendered into the other half, the rendered depth
// agrees with the measured depth on the structure. The thresholds sit a
// few points under what the model reaches (APC 88 %, 7-Scenes 93 %, see
// README.md "Measured"): a wrong pose direction, depth unit or renderer
// drops them to a few percent.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "engine/vision/io/dataset.h"
#include "engine/vision/place/background_model.h"
#include "engine/vision/place/background_render.h"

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

struct Split {
  int64_t first = 0, stride = 2;
};

// Builds from frames first, first + stride, ... of `path` (train) and
// renders into the frames in between (test): the share of test pixels with
// valid depth and label 0 (structure) whose rendered depth is within
// `tol_m`. Labelled pixels (APC's objects) stay out of the model.
double RenderAgreement(const std::string& path, const BackgroundOptions& model,
                       bool use_labels, double tol_m) {
  DatasetOptions train;
  train.stride = 2;
  train.labels = use_labels;
  StatusOr<std::unique_ptr<DatasetReader>> reader = OpenDataset(path, train);
  EXPECT_TRUE(reader.ok()) << reader.status().ToString();
  if (!reader.ok()) return 0;
  InstanceTable table;
  table.instances[1] = InstanceInfo{1, "object", true, {}, ""};
  StatusOr<BackgroundBuilder> builder = BackgroundBuilder::Create(model, table);
  EXPECT_TRUE(builder.ok()) << builder.status().ToString();
  if (!builder.ok()) return 0;
  const auto labels_of = [&](const RigFrame& f, size_t c) {
    if (!use_labels || c >= f.labels.size() || !f.labels[c]) return cv::Mat();
    cv::Mat ids = f.labels[c]->ids.clone();
    ids.setTo(1, ids != 0);
    return ids;
  };
  for (int64_t i = 0; i < (*reader)->num_frames(); ++i) {
    StatusOr<RigFrame> f = (*reader)->ReadFrame(i);
    EXPECT_TRUE(f.ok()) << f.status().ToString();
    if (!f.ok()) return 0;
    for (size_t c = 0; c < f->images.size(); ++c) {
      if (!f->world_from_camera[c]) continue;
      EXPECT_TRUE(builder
                      ->Insert((*reader)->rig().cameras[c],
                               *f->world_from_camera[c], f->images[c].depth,
                               f->images[c].color, labels_of(*f, c))
                      .ok());
    }
  }
  const BackgroundModel built = builder->Finish("real_data_test");
  DatasetOptions test = train;
  test.first = 1;
  StatusOr<std::unique_ptr<DatasetReader>> held_out = OpenDataset(path, test);
  EXPECT_TRUE(held_out.ok()) << held_out.status().ToString();
  if (!held_out.ok()) return 0;
  const BackgroundRenderer renderer(built, BackgroundRenderOptions{});
  BackgroundRender out;
  int64_t structure = 0, agree = 0;
  for (int64_t i = 0; i < (*held_out)->num_frames(); ++i) {
    StatusOr<RigFrame> f = (*held_out)->ReadFrame(i);
    if (!f.ok()) return 0;
    for (size_t c = 0; c < f->images.size(); ++c) {
      if (!f->world_from_camera[c]) continue;
      renderer.Render((*held_out)->rig().cameras[c], *f->world_from_camera[c],
                      &out);
      const cv::Mat& depth = f->images[c].depth;
      const cv::Mat ids = labels_of(*f, c);
      for (int r = 0; r < depth.rows; ++r) {
        for (int col = 0; col < depth.cols; ++col) {
          const float d = depth.at<float>(r, col);
          if (d < model.min_depth_m || d <= 0 || d > model.max_range_m) {
            continue;
          }
          if (!ids.empty() && ids.at<int32_t>(r, col) != 0) continue;
          ++structure;
          agree += std::abs(out.depth.at<float>(r, col) - d) <= tol_m;
        }
      }
    }
  }
  EXPECT_GT(structure, 0);
  return structure > 0 ? static_cast<double>(agree) / structure : 0;
}

TEST(BackgroundRealData, ApcShelfRendersIntoHeldOutViews) {
  const std::string path = DataPath("apc2016-shelf-scene0000/scene-0000");
  REQUIRE_DATA(path);
  BackgroundOptions model;
  model.resolution_m = 0.005;  // a shelf bin, not a room
  model.max_range_m = 2.0;
  model.min_depth_m = 0.25;    // the gripper in view
  model.unlabelled_is_structure = true;  // label 0 is the shelf
  const double agree = RenderAgreement(path, model, true, 0.03);
  std::cout << "APC: rendered depth within 3 cm on " << 100 * agree
            << " % of the shelf pixels of the held-out views\n";
  EXPECT_GT(agree, 0.84);
}

TEST(BackgroundRealData, SevenScenesRendersIntoHeldOutFrames) {
  const std::string path = DataPath("7scenes-redkitchen-a");
  REQUIRE_DATA(path);
  BackgroundOptions model;  // room defaults: 2 cm, every 2nd pixel
  const double agree = RenderAgreement(path, model, false, 0.03);
  std::cout << "7-Scenes: rendered depth within 3 cm on " << 100 * agree
            << " % of the pixels of the held-out frames\n";
  EXPECT_GT(agree, 0.89);
}

}  // namespace
}  // namespace rir
