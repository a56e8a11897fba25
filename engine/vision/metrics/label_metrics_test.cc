// The §7 metric on small hand-computed label maps: every case of δ_i and of
// the precision denominator, category vs instance level, "no new", pixel
// exclusion, place sums, overlap matching and input errors.

#include "engine/vision/metrics/label_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rir {
namespace {

InstanceInfo Info(int32_t id, const std::string& category,
                  const std::string& status = "static") {
  InstanceInfo info;
  info.id = id;
  info.category = category;
  info.status = status;
  return info;
}

// Ground truth: 1 mug, 2 mug, 3 book, 4 bottle (new).
InstanceTable TruthTable() {
  InstanceTable table;
  for (const InstanceInfo& info :
       {Info(1, "mug"), Info(2, "mug"), Info(3, "book"),
        Info(4, "bottle", "new")}) {
    table.instances[info.id] = info;
  }
  return table;
}

cv::Mat Ids(std::initializer_list<int32_t> values, int cols) {
  cv::Mat m(static_cast<int>(values.size()) / cols, cols, CV_32SC1);
  int i = 0;
  for (int32_t v : values) m.at<int32_t>(i / cols, i % cols) = v, ++i;
  return m;
}

TEST(LabelMetricsTest, EveryCaseOfTheFormula) {
  // One pixel per case (columns):
  //  0: t=1 l=1   old, right          δ=1, in denominator
  //  1: t=1 l=2   old, wrong instance of the right category
  //  2: t=1 l=3   old, wrong category
  //  3: t=1 l=0   old, no label       δ=0, not in denominator
  //  4: t=4 l=0   new, no label       δ=1, in denominator
  //  5: t=4 l=1   new, labelled       δ=0, not in denominator
  //  6: t=0 l=1   not annotated: excluded
  //  7: t=3 l=3   no valid depth: excluded
  cv::Mat truth = Ids({1, 1, 1, 1, 4, 4, 0, 3}, 8);
  cv::Mat pred = Ids({1, 2, 3, 0, 0, 1, 1, 3}, 8);
  cv::Mat depth(1, 8, CV_32FC1, cv::Scalar(1.0f));
  depth.at<float>(0, 7) = 0.0f;
  LabelEvaluator eval(TruthTable(), TruthTable(), LabelMatch{});
  StatusOr<LabelScores> s = eval.Evaluate(truth, depth, pred);
  ASSERT_TRUE(s.ok()) << s.status();

  EXPECT_EQ(s->instance.evaluated, 6);
  EXPECT_EQ(s->instance.correct, 2);    // columns 0, 4
  EXPECT_EQ(s->instance.predicted, 4);  // columns 0, 1, 2, 4
  EXPECT_DOUBLE_EQ(s->instance.recall(), 2.0 / 6.0);
  EXPECT_DOUBLE_EQ(s->instance.precision(), 2.0 / 4.0);

  EXPECT_EQ(s->category.evaluated, 6);
  EXPECT_EQ(s->category.correct, 3);  // column 1 becomes right (mug = mug)
  EXPECT_EQ(s->category.predicted, 4);

  // No new: columns 4 and 5 leave I.
  EXPECT_EQ(s->instance_no_new.evaluated, 4);
  EXPECT_EQ(s->instance_no_new.correct, 1);
  EXPECT_EQ(s->instance_no_new.predicted, 3);
  EXPECT_EQ(s->category_no_new.correct, 2);
  EXPECT_DOUBLE_EQ(s->category_no_new.precision(), 2.0 / 3.0);
}

TEST(LabelMetricsTest, NaNDepthIsNotValid) {
  cv::Mat truth = Ids({1, 1}, 2);
  cv::Mat pred = Ids({1, 1}, 2);
  cv::Mat depth(1, 2, CV_32FC1, cv::Scalar(1.0f));
  depth.at<float>(0, 1) = std::nanf("");
  LabelEvaluator eval(TruthTable(), TruthTable(), LabelMatch{});
  StatusOr<LabelScores> s = eval.Evaluate(truth, depth, pred);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->instance.evaluated, 1);
}

TEST(LabelMetricsTest, NothingPredictedGivesNaNPrecisionAndZeroRecall) {
  cv::Mat truth = Ids({1, 3}, 2);
  cv::Mat pred = Ids({0, 0}, 2);
  cv::Mat depth(1, 2, CV_32FC1, cv::Scalar(2.0f));
  LabelEvaluator eval(TruthTable(), TruthTable(), LabelMatch{});
  StatusOr<LabelScores> s = eval.Evaluate(truth, depth, pred);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_DOUBLE_EQ(s->instance.recall(), 0.0);
  EXPECT_TRUE(std::isnan(s->instance.precision()));
}

TEST(LabelMetricsTest, PlaceScoresArePixelSumsNotImageMeans) {
  LabelEvaluator eval(TruthTable(), TruthTable(), LabelMatch{});
  cv::Mat depth1(1, 1, CV_32FC1, cv::Scalar(1.0f));
  cv::Mat depth3(1, 3, CV_32FC1, cv::Scalar(1.0f));
  // Image a: 1 pixel, right. Image b: 3 pixels, all wrong.
  StatusOr<LabelScores> a = eval.Evaluate(Ids({1}, 1), depth1, Ids({1}, 1));
  StatusOr<LabelScores> b =
      eval.Evaluate(Ids({3, 3, 3}, 3), depth3, Ids({1, 1, 1}, 3));
  ASSERT_TRUE(a.ok() && b.ok());
  LabelScores place;
  place += *a;
  place += *b;
  EXPECT_DOUBLE_EQ(place.instance.recall(), 0.25);  // mean of images: 0.5
  EXPECT_DOUBLE_EQ(place.instance.precision(), 0.25);
}

TEST(LabelMetricsTest, OverlapMatchMapsForeignIdsAndPenalisesMerges) {
  // Predictions carry their own ids: 10 covers object 1 and part of 3
  // (a merge), 11 covers the rest of 3, 12 covers nothing annotated.
  cv::Mat truth = Ids({1, 1, 1, 3, 3, 3, 0}, 7);
  cv::Mat pred = Ids({10, 10, 10, 10, 11, 11, 12}, 7);
  cv::Mat depth(1, 7, CV_32FC1, cv::Scalar(1.0f));
  OverlapMatcher matcher;
  ASSERT_TRUE(matcher.Add(truth, depth, pred).ok());
  LabelMatch match = matcher.Match();
  EXPECT_EQ(match.TruthOf(10), 1);
  EXPECT_EQ(match.TruthOf(11), 3);
  EXPECT_EQ(match.TruthOf(12), 0);  // never overlapped: stands for nothing

  InstanceTable predicted;
  predicted.instances[10] = Info(10, "mug");
  predicted.instances[11] = Info(11, "book");
  predicted.instances[12] = Info(12, "book");
  LabelEvaluator eval(TruthTable(), predicted, match);
  StatusOr<LabelScores> s = eval.Evaluate(truth, depth, pred);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->instance.evaluated, 6);
  EXPECT_EQ(s->instance.correct, 5);  // the merged pixel of 3 is wrong
  EXPECT_EQ(s->category.correct, 5);  // 10 is a mug, pixel 3 is a book
}

TEST(LabelMetricsTest, ErrorsNameTheImageAndTheProblem) {
  LabelEvaluator eval(TruthTable(), TruthTable(), LabelMatch{});
  cv::Mat depth(1, 2, CV_32FC1, cv::Scalar(1.0f));
  StatusOr<LabelScores> size =
      eval.Evaluate(Ids({1, 1}, 2), depth, Ids({1}, 1), "cam0/000003");
  ASSERT_FALSE(size.ok());
  EXPECT_NE(size.status().message().find("cam0/000003: sizes differ"),
            std::string::npos)
      << size.status();

  StatusOr<LabelScores> unknown_truth =
      eval.Evaluate(Ids({9, 1}, 2), depth, Ids({1, 1}, 2), "img");
  ASSERT_FALSE(unknown_truth.ok());
  EXPECT_NE(unknown_truth.status().message().find("ground-truth id 9"),
            std::string::npos);

  StatusOr<LabelScores> unknown_pred =
      eval.Evaluate(Ids({1, 1}, 2), depth, Ids({1, 7}, 2), "img");
  ASSERT_FALSE(unknown_pred.ok());
  EXPECT_NE(unknown_pred.status().message().find("predicted id 7"),
            std::string::npos);

  cv::Mat depth16(1, 2, CV_16UC1, cv::Scalar(1));
  EXPECT_FALSE(eval.Evaluate(Ids({1, 1}, 2), depth16, Ids({1, 1}, 2)).ok());
}

}  // namespace
}  // namespace rir
