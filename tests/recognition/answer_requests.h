#pragma once
// The simulated human of the whole-graph recognition tests: every requested
// view of a test run answered from the test sequence's ground truth, one
// polygon (outer contour) per chosen instance seen there with at least
// 100 px, labelled with the instance's category and grouped by its id.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>
#include <vector>

#include "engine/vision/io/annotation_bundle.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/labelme.h"

namespace rir::testing {

// Answers the requests of `run` (RUN/requests) for the ground-truth
// instances `chosen` accepts; returns the ids answered.
inline std::set<int32_t> AnswerRequestsFromTruth(
    const std::filesystem::path& run, const std::filesystem::path& sequence,
    const std::function<bool(const InstanceInfo&)>& chosen) {
  namespace fs = std::filesystem;
  StatusOr<InstanceTable> truth =
      ReadInstanceTable((sequence / "instances.yaml").string());
  EXPECT_TRUE(truth.ok()) << truth.status();
  StatusOr<AnnotationBundle> bundle =
      ReadAnnotationBundle((run / "requests").string());
  EXPECT_TRUE(bundle.ok()) << bundle.status();
  std::set<int32_t> answered;
  if (!truth.ok() || !bundle.ok()) return answered;
  for (const AnnotationTask& t : bundle->tasks) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06lld.png",
                  static_cast<long long>(t.tick));
    StatusOr<cv::Mat> gt =
        ReadLabelImage((sequence / "labels" / t.camera / name).string());
    EXPECT_TRUE(gt.ok()) << gt.status();
    if (!gt.ok()) continue;
    LabelMeDocument doc;
    doc.image_path = fs::path(t.image).filename().string();
    doc.image_width = t.width;
    doc.image_height = t.height;
    for (const auto& [id, info] : truth->instances) {
      if (!chosen(info)) continue;
      const cv::Mat mask = *gt == id;
      if (cv::countNonZero(mask) < 100) continue;
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(mask, contours, cv::RETR_EXTERNAL,
                       cv::CHAIN_APPROX_SIMPLE);
      for (const auto& c : contours) {
        if (c.size() < 3 || cv::contourArea(c) < 50) continue;
        LabelMeShape shape;
        shape.label = info.category;
        shape.group_id = id;
        for (const cv::Point& p : c) shape.points.emplace_back(p.x, p.y);
        doc.shapes.push_back(std::move(shape));
        answered.insert(id);
      }
    }
    const Status written =
        WriteLabelMe(doc, (fs::path(bundle->dir) / t.annotation).string());
    EXPECT_TRUE(written.ok()) << written;
  }
  return answered;
}

}  // namespace rir::testing
