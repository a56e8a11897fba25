// LabelMe import (validation errors name file and shape), rasterisation with
// local ids from group_id, round trip, atomic writing and COCO export.

#include "engine/vision/io/labelme.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace rir {
namespace {

const char kGood[] = R"({
  "version": "5.2.1", "imagePath": "..\\color\\000005.png",
  "imageWidth": 20, "imageHeight": 10, "imageData": null,
  "shapes": [
    {"label": "mug", "points": [[1, 1], [5, 1], [5, 4], [1, 4]],
     "group_id": 7, "shape_type": "polygon", "flags": {}},
    {"label": "book", "points": [[10, 2], [14, 8]], "group_id": null,
     "shape_type": "rectangle"},
    {"label": "mug", "points": [[1, 7], [3, 7], [3, 9]], "group_id": 7}
  ]})";

Status ParseError(const std::string& text, LabelMeExpectation expect = {}) {
  StatusOr<LabelMeDocument> doc = ParseLabelMe(text, "task/a.json", expect);
  return doc.ok() ? Status::Ok() : doc.status();
}

void ExpectError(const Status& s, const std::string& part) {
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(part), std::string::npos) << s;
}

std::string WithShape(const std::string& shape) {
  return R"({"imagePath": "000005.png", "imageWidth": 20, "imageHeight": 10,
             "shapes": [{"label": "mug", "points": [[1,1],[4,1],[4,4]]}, )" +
         shape + "]}";
}

TEST(LabelMeTest, ParsesAndRasterisesWithLocalIdsFromGroupId) {
  StatusOr<LabelMeDocument> doc =
      ParseLabelMe(kGood, "a.json", {"000005.png", 20, 10});
  ASSERT_TRUE(doc.ok()) << doc.status();
  ASSERT_EQ(doc->shapes.size(), 3u);
  EXPECT_EQ(doc->shapes[0].group_id, 7);
  EXPECT_EQ(doc->shapes[1].group_id, -1);
  StatusOr<RasterizedLabelMe> r = RasterizeLabelMe(*doc, "a.json");
  ASSERT_TRUE(r.ok()) << r.status();
  // Group 7 (two polygons) is local id 1, the rectangle local id 2.
  ASSERT_EQ(r->labels.size(), 2u);
  EXPECT_EQ(r->labels.at(1), "mug");
  EXPECT_EQ(r->labels.at(2), "book");
  EXPECT_EQ(r->shapes.at(1), (std::vector<int>{0, 2}));
  EXPECT_EQ(r->ids.at<int32_t>(2, 3), 1);   // inside the first polygon
  EXPECT_EQ(r->ids.at<int32_t>(8, 2), 1);   // inside the second part
  EXPECT_EQ(r->ids.at<int32_t>(5, 12), 2);  // inside the rectangle
  EXPECT_EQ(r->ids.at<int32_t>(0, 0), 0);
  EXPECT_EQ(r->ids.at<int32_t>(5, 7), 0);
  // The 4x3 pixel square (vertices on pixel centres) covers 5 x 4 pixels.
  EXPECT_EQ(cv::countNonZero(r->ids(cv::Rect(0, 0, 8, 6)) == 1), 20);
}

TEST(LabelMeTest, BadJsonNamesTheFile) {
  ExpectError(ParseError("{\"imagePath\": "), "task/a.json: bad JSON");
}

// nlohmann-json throws out_of_range, not parse_error, for a number too
// large for a double (found by fuzz/labelme_fuzz.cc).
TEST(LabelMeTest, NumberTooLargeForADoubleNamesTheFile) {
  ExpectError(ParseError(R"({"imagePath": "000005.png", "imageWidth": 6e666,
                             "imageHeight": 10, "shapes": []})"),
              "task/a.json: bad JSON");
}

// An image size that does not fit an int is refused, not wrapped around
// (4294967316 would become 20).
TEST(LabelMeTest, ImageSizeOutsideTheIntRangeIsRefused) {
  for (const char* width : {"4294967316", "-4294967276", "100001"}) {
    ExpectError(ParseError(std::string(R"({"imagePath": "000005.png",
                 "imageWidth": )") +
                           width + R"(, "imageHeight": 10, "shapes": []})"),
                "task/a.json: \"imageWidth\" must be in 1..100000 px");
  }
}

TEST(LabelMeTest, PolygonWithTwoPointsNamesTheShape) {
  ExpectError(
      ParseError(WithShape(R"({"label": "cup", "points": [[1, 1], [2, 2]]})")),
      "task/a.json: shapes[1]: polygon \"cup\" has 2 points");
}

TEST(LabelMeTest, UnknownImageIsRefused) {
  ExpectError(ParseError(kGood, {"000006.png", 20, 10}),
              "is not the annotated image \"000006.png\"");
  ExpectError(ParseError(kGood, {"000005.png", 640, 480}),
              "image size 20x10 differs");
}

TEST(LabelMeTest, CoordinatesOutsideTheImageNameShapeAndPoint) {
  ExpectError(ParseError(WithShape(
                  R"({"label": "cup", "points": [[1, 1], [25, 2], [3, 3]]})")),
              "shapes[1]: points[1] = (25, 2) is outside the 20x10 image");
  ExpectError(ParseError(WithShape(
                  R"({"label": "cup", "points": [[1, -3], [5, 2], [3, 3]]})")),
              "shapes[1]: points[0]");
  // The border itself (half a pixel out) is still on the image.
  EXPECT_TRUE(ParseError(WithShape(R"({"label": "cup",
      "points": [[-0.5, -0.5], [19.5, -0.5], [19.5, 9.5]]})"))
                  .ok());
}

TEST(LabelMeTest, OtherMalformedShapes) {
  ExpectError(
      ParseError(WithShape(R"({"label": "", "points": [[1,1],[2,1],[2,2]]})")),
      "shapes[1]: empty label");
  ExpectError(
      ParseError(WithShape(
          R"({"label": "a", "points": [[1,1]], "shape_type": "circle"})")),
      "shape_type \"circle\" is not supported");
  ExpectError(ParseError(WithShape(
                  R"({"label": "a", "points": [[1,"x"],[2,1],[2,2]]})")),
              "shapes[1]: points[0] is not [x, y]");
  ExpectError(ParseError(WithShape(R"({"label": "book", "group_id": 0,
      "points": [[1,1],[2,1],[2,2]]}, {"label": "mug", "group_id": 0,
      "points": [[1,1],[2,1],[2,2]]})")),
              "shapes[2]: group_id 0 is \"mug\" but shapes[1]");
  ExpectError(ParseError(R"({"imagePath": "a.png", "imageWidth": 20,
      "imageHeight": 10})"),
              "needs an array \"shapes\"");
  ExpectError(ParseError("[1, 2]"), "top level is not a JSON object");
}

TEST(LabelMeTest, WriteReadRoundTripAndBadDocumentKeepsGoodFile) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("rir_labelme_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  StatusOr<LabelMeDocument> doc = ParseLabelMe(kGood, "a.json");
  ASSERT_TRUE(doc.ok());
  const std::string path = (dir / "000005.json").string();
  ASSERT_TRUE(WriteLabelMe(*doc, path).ok());
  StatusOr<LabelMeDocument> back = ReadLabelMe(path, {"000005.png", 20, 10});
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->shapes.size(), doc->shapes.size());
  for (size_t i = 0; i < doc->shapes.size(); ++i) {
    EXPECT_EQ(back->shapes[i].label, doc->shapes[i].label);
    EXPECT_EQ(back->shapes[i].points, doc->shapes[i].points);
    EXPECT_EQ(back->shapes[i].group_id, doc->shapes[i].group_id);
  }
  LabelMeDocument bad = *doc;
  bad.shapes[0].points.resize(2);
  ExpectError(WriteLabelMe(bad, path), "shapes[0]");
  EXPECT_TRUE(ReadLabelMe(path).ok());  // the good file is still there
  std::filesystem::remove_all(dir);
}

TEST(LabelMeTest, CocoExportHasOneAnnotationPerInstance) {
  StatusOr<LabelMeDocument> doc = ParseLabelMe(kGood, "a.json");
  ASSERT_TRUE(doc.ok());
  AnnotationSet set;
  set.camera_names = {"cam0", "cam1"};
  set.categories = {"book", "mug", "chair"};
  set.images[ImageKey{5, 1}] = *doc;
  StatusOr<std::string> text = FormatCocoJson(set);
  ASSERT_TRUE(text.ok()) << text.status();
  nlohmann::json coco = nlohmann::json::parse(*text);
  ASSERT_EQ(coco["images"].size(), 1u);
  EXPECT_EQ(coco["images"][0]["file_name"], "cam1/000005.png");
  EXPECT_EQ(coco["categories"].size(), 3u);
  ASSERT_EQ(coco["annotations"].size(), 2u);
  const nlohmann::json& mug = coco["annotations"][0];
  EXPECT_EQ(mug["category_id"], 2);           // "mug" is the 2nd category
  EXPECT_EQ(mug["segmentation"].size(), 2u);  // two polygons, one instance
  const nlohmann::json& book = coco["annotations"][1];
  EXPECT_EQ(book["category_id"], 1);
  EXPECT_EQ(book["bbox"], nlohmann::json({10, 2, 5, 7}));
  EXPECT_EQ(book["area"], 35);
}

}  // namespace
}  // namespace rir

namespace rir {
namespace {

TEST(LabelMeTest, CanonicalCategoryMapsHumanSpellingsBack) {
  const std::vector<std::string> list = {"coffee_mug", "box",
                                         "kleenex_tissue_box"};
  EXPECT_EQ(CanonicalCategory("Coffee Mug", list), "coffee_mug");
  EXPECT_EQ(CanonicalCategory("  coffee-mugs ", list), "coffee_mug");
  EXPECT_EQ(CanonicalCategory("BOXES", list), "box");
  EXPECT_EQ(CanonicalCategory("Kleenex  tissue box", list),
            "kleenex_tissue_box");
  // Not in the list: normalised, so two humans typing it agree.
  EXPECT_EQ(CanonicalCategory("Desk_Lamp", list), "desk lamp");
  EXPECT_EQ(CanonicalCategory("desk lamp", list), "desk lamp");
}

}  // namespace
}  // namespace rir
