// APC label decoding: the lookup table on synthetic values with known
// answers, its error messages, and the verified object indices checked on
// the real scene in $RIR_DATA_DIR against data that does not come from the
// segm images (the network masks in masks/).
#include "engine/vision/io/apc_labels.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/image_io.h"

namespace rir {
namespace {

const std::vector<std::string> kScene = {
    "creativity_chenille_stems", "i_am_a_bunny_book", "kleenex_tissue_box",
    "laugh_out_loud_joke_book"};

TEST(ApcLabelDecoder, LookupTableMapsEveryValueOfTheScene) {
  // Scene order differs from index order on purpose: ids follow the scene.
  auto decoder = ApcLabelDecoder::Create(
      {"laugh_out_loud_joke_book", "creativity_chenille_stems"}, "cam.info");
  ASSERT_TRUE(decoder.ok()) << decoder.status();
  EXPECT_EQ(decoder->InstanceOf(0), 0);
  EXPECT_EQ(decoder->InstanceOf(24 * 6), 1);
  EXPECT_EQ(decoder->InstanceOf(8 * 6), 2);
  // Everything else is invalid: other multiples of 6, non-multiples,
  // negatives and values past the table.
  for (int value = 1; value < 300; ++value) {
    if (value == 48 || value == 144) continue;
    EXPECT_EQ(decoder->InstanceOf(value), -1) << value;
  }
  EXPECT_EQ(decoder->InstanceOf(-6), -1);
  EXPECT_EQ(decoder->InstanceOf(65535), -1);

  cv::Mat values = (cv::Mat_<int32_t>(2, 3) << 0, 48, 144, 144, 0, 48);
  StatusOr<cv::Mat> ids = decoder->Decode(values, "x.segm.png");
  ASSERT_TRUE(ids.ok()) << ids.status();
  const cv::Mat expected = (cv::Mat_<int32_t>(2, 3) << 0, 2, 1, 1, 0, 2);
  EXPECT_EQ(cv::countNonZero(*ids != expected), 0);
}

TEST(ApcLabelDecoder, BadValuesNameFilePixelAndMeaning) {
  auto decoder = ApcLabelDecoder::Create({"kleenex_tissue_box"}, "cam.info");
  ASSERT_TRUE(decoder.ok()) << decoder.status();
  struct Case {
    int value;
    std::string says;
  };
  for (const Case& c :
       {Case{7, "not a positive multiple of 6"},
        Case{48, "creativity_chenille_stems, which the scene does not list"},
        Case{6, "index 1 is not a verified APC object"},
        Case{600, "index 100 is not a verified APC object"}}) {
    cv::Mat values(3, 4, CV_32SC1, cv::Scalar(132));
    values.at<int32_t>(2, 1) = c.value;
    StatusOr<cv::Mat> ids = decoder->Decode(values, "f.segm.png");
    ASSERT_FALSE(ids.ok()) << c.value;
    const std::string message = ids.status().ToString();
    EXPECT_NE(message.find("f.segm.png: label value " +
                           std::to_string(c.value) + " at (1, 2)"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find(c.says), std::string::npos) << message;
  }
  EXPECT_FALSE(decoder->Decode(cv::Mat(2, 2, CV_8UC1), "g.png").ok());
}

TEST(ApcLabelDecoder, UnverifiedOrRepeatedObjectsAreRejected) {
  auto unknown = ApcLabelDecoder::Create(
      {"kleenex_tissue_box", "dasani_water_bottle"}, "scene/cam.info.txt");
  ASSERT_FALSE(unknown.ok());
  const std::string message = unknown.status().ToString();
  EXPECT_NE(message.find("scene/cam.info.txt: object 'dasani_water_bottle' "
                         "has no verified APC 2016 label index"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("22 kleenex_tissue_box"), std::string::npos);
  EXPECT_FALSE(
      ApcLabelDecoder::Create({"i_am_a_bunny_book", "i_am_a_bunny_book"}, "s")
          .ok());
  EXPECT_EQ(VerifiedApcIndex("creativity_chenille_stems"), 8);
  EXPECT_EQ(VerifiedApcIndex("i_am_a_bunny_book"), 19);
  EXPECT_EQ(VerifiedApcIndex("kleenex_tissue_box"), 22);
  EXPECT_EQ(VerifiedApcIndex("laugh_out_loud_joke_book"), 24);
  EXPECT_FALSE(VerifiedApcIndex("command_hooks").has_value());
}

std::string SceneDir() {
  const char* dir = std::getenv("RIR_DATA_DIR");
  return dir ? std::string(dir) + "/apc2016-shelf-scene0000/scene-0000" : "";
}

// The real segm images hold exactly 0 and 6 x the four verified indices,
// and each object's network mask (an independent source: the FCN's
// per-object probability) is highest, summed over the ten views, on the
// region decoded as that object. Swapping two indices would fail this.
TEST(ApcLabelDecoder, VerifiedIndicesAgreeWithTheSceneMasks) {
  const std::string dir = SceneDir();
  if (dir.empty() || !std::filesystem::exists(dir + "/masks")) {
    GTEST_SKIP() << "real data not found: set RIR_DATA_DIR to "
                    "shared/data/real (looked for "
                 << dir << "/masks)";
  }
  auto decoder = ApcLabelDecoder::Create(kScene, dir + "/cam.info.txt");
  ASSERT_TRUE(decoder.ok()) << decoder.status();
  std::set<int32_t> values_seen;
  // mass[object][instance]: summed mask probability, and pixel counts.
  std::map<size_t, std::map<int32_t, double>> mass;
  std::map<int32_t, double> pixels;
  for (int view = 0; view < 10; ++view) {
    char stem[32];
    std::snprintf(stem, sizeof(stem), "frame-%06d", view);
    const std::string segm = dir + "/segm/" + stem + ".segm.png";
    StatusOr<cv::Mat> values = ReadLabelImage(segm);
    ASSERT_TRUE(values.ok()) << values.status();
    for (auto it = values->begin<int32_t>(); it != values->end<int32_t>();
         ++it) {
      values_seen.insert(*it);
    }
    StatusOr<cv::Mat> ids = decoder->Decode(*values, segm);
    ASSERT_TRUE(ids.ok()) << ids.status();
    std::map<int32_t, cv::Mat> regions;
    for (int32_t id = 1; id <= 4; ++id) {
      regions[id] = *ids == id;
      pixels[id] += cv::countNonZero(regions[id]);
    }
    for (size_t o = 0; o < kScene.size(); ++o) {
      const std::string path =
          dir + "/masks/" + stem + "." + kScene[o] + ".mask.png";
      const cv::Mat mask = cv::imread(path, cv::IMREAD_UNCHANGED);
      ASSERT_EQ(mask.type(), CV_16UC1) << path;
      for (int32_t id = 1; id <= 4; ++id) {
        const int n = cv::countNonZero(regions[id]);
        if (n > 0) mass[o][id] += cv::mean(mask, regions[id])[0] * n;
      }
    }
  }
  EXPECT_EQ(values_seen, (std::set<int32_t>{0, 48, 114, 132, 144}));
  for (size_t o = 0; o < kScene.size(); ++o) {
    int32_t best = 0;
    double best_mean = -1;
    for (int32_t id = 1; id <= 4; ++id) {
      ASSERT_GT(pixels[id], 0);
      const double mean = mass[o][id] / pixels[id];
      if (mean > best_mean) {
        best_mean = mean;
        best = id;
      }
    }
    EXPECT_EQ(best, static_cast<int32_t>(o + 1)) << kScene[o];
  }
}

}  // namespace
}  // namespace rir
