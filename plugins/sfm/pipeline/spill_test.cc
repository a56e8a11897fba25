// The SfM on keypoints spilled to a FeatureStore (descriptors, cv::KeyPoints
// and coarse depth maps read back from the file) gives exactly the result
// of the same keypoints held in memory.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/vision/io/dataset.h"
#include "engine/vision/features/feature_store.h"
#include "plugins/sfm/pipeline/keypoints.h"
#include "plugins/sfm/pipeline/memory_accounting.h"
#include "plugins/sfm/pipeline/panoramic_sfm.h"

namespace rir::sfm {
namespace {

constexpr int kFrames = 16;

// The report without its "time_s" entries (wall times differ run to run).
nlohmann::json WithoutTimes(nlohmann::json j) {
  if (j.is_object()) {
    j.erase("time_s");
    for (auto& [key, value] : j.items()) value = WithoutTimes(value);
  } else if (j.is_array()) {
    for (auto& value : j) value = WithoutTimes(value);
  }
  return j;
}

TEST(SpillTest, SpilledKeypointsAndCoarseDepthGiveTheSameResult) {
  const char* data = std::getenv("RIR_DATA_DIR");
  const std::string path =
      data ? std::string(data) + "/7scenes-redkitchen-a" : "";
  if (path.empty() || !std::filesystem::exists(path)) {
    GTEST_SKIP() << "real data not found (RIR_DATA_DIR): " << path;
  }
  auto reader = OpenDataset(path, {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  const Rig rig = (*reader)->rig();
  // A store without cache: every read in the spilled run is from the file.
  auto created = FeatureStore::Create(::testing::TempDir(), 0);
  ASSERT_TRUE(created.ok()) << created.status();
  std::shared_ptr<FeatureStore> store = std::move(*created);
  std::vector<FrameKeypoints> held, spilled;
  for (int64_t n = 0; n < kFrames && n < (*reader)->num_frames(); ++n) {
    auto frame = (*reader)->ReadFrame(n);
    ASSERT_TRUE(frame.ok()) << frame.status();
    auto k = ExtractFrameKeypoints(rig, *frame, {});
    ASSERT_TRUE(k.ok()) << k.status();
    held.push_back(*k);
    ASSERT_TRUE(SpillToStore(store, &*k).ok());
    // What stays in the frame: points and colours, no coarse depth.
    EXPECT_TRUE(k->coarse_depth.empty());
    EXPECT_GE(k->coarse_depth_id, 0);
    EXPECT_EQ(AccountFrame(*k).coarse_depth, 0);
    EXPECT_GT(AccountFrame(held.back()).coarse_depth, 0);
    spilled.push_back(std::move(*k));
  }
  ASSERT_EQ(spilled.size(), static_cast<size_t>(kFrames));
  SfmOptions options;
  options.planar = false;  // hand-held
  auto a = RunPanoramicSfm(rig, held, options);
  auto b = RunPanoramicSfm(rig, spilled, options);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_GT(store->reads_from_file(), 0);
  ASSERT_EQ(a->world_from_base.size(), b->world_from_base.size());
  int placed = 0;
  for (size_t n = 0; n < a->world_from_base.size(); ++n) {
    ASSERT_EQ(a->world_from_base[n].has_value(),
              b->world_from_base[n].has_value());
    if (!a->world_from_base[n]) continue;
    ++placed;
    EXPECT_EQ(a->world_from_base[n]->translation,
              b->world_from_base[n]->translation);
    EXPECT_EQ(a->world_from_base[n]->rotation.coeffs(),
              b->world_from_base[n]->rotation.coeffs());
  }
  EXPECT_GE(placed, kFrames / 2);
  // Same pairs, the same dense-check figures, the same report (but for the
  // measured times).
  EXPECT_EQ(WithoutTimes(nlohmann::json::parse(a->ReportJson())),
            WithoutTimes(nlohmann::json::parse(b->ReportJson())));
}

}  // namespace
}  // namespace rir::sfm
