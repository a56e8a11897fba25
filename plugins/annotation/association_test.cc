// SimulatedAnnotator -> AssociateInstances -> PropagateLabels on a synthetic
// scene with a planted merge trap: two adjacent boxes of one category whose
// front faces are flush, seen by two annotated views, one of them with a
// 4 cm pose error so that labels of one box spill onto the other.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "engine/runtime/node_runner.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/labelme.h"
#include "engine/vision/io/rig_sequence_writer.h"
#include "engine/vision/metrics/label_metrics.h"
#include "plugins/annotation/test_scene.h"

namespace rir::annotation {
namespace {

using testing::Box;
using testing::BoxesTruth;
using testing::LookAt;
using testing::RenderFrame;
using testing::TestRig;

// The paper's rule without its one-to-one pairing, and without the guards
// this node adds (the seen share, one object per polygon group and image).
constexpr const char* kNaive =
    "one_to_one: false, one_per_image: false, min_seen_share: 0";

class AssociationTest : public testing::AnnotationNodeTest {
 protected:
  void SetUp() override {
    AnnotationNodeTest::SetUp();
    rig_ = TestRig();
    boxes_ = {Box{{2.0, -0.4, 0.5}, {2.4, 0.0, 1.0}, 1, {60, 120, 200}},
              Box{{2.0, 0.0, 0.5}, {2.4, 0.4, 1.0}, 2, {60, 120, 200}},
              Box{{1.9, 0.6, 0.5}, {2.0, 0.7, 0.65}, 3, {30, 30, 30}},
              Box{{3.0, -4.0, 0.0}, {3.1, 4.0, 2.5}, 10, {200, 200, 200}}};
    for (int i = 0; i < 6; ++i) {
      const double y = -0.3 + 0.12 * i;
      const Rigid3d pose = LookAt({0.2 * (i % 2), y, 1.1}, {2.0, 0.1, 0.8});
      frames_.push_back(RenderFrame(boxes_, rig_, pose, i));
    }
  }
  void Feed(NodeRunner& runner) const {
    runner.SetSide("SEQUENCE", InMemorySequencePacket(rig_, frames_).value());
    runner.SetSide("RIG", Packet::Make(rig_));
  }
  AnnotationSet Annotate() const {
    NodeRunner runner(
        "type: annotation/SimulatedAnnotator\nparams: {ticks: [0, 5]}");
    EXPECT_TRUE(runner.status().ok()) << runner.status();
    Feed(runner);
    runner.SetSide("TRUTH", Packet::Make(BoxesTruth()));
    Status run = runner.Run();
    EXPECT_TRUE(run.ok()) << run;
    return *runner.Outputs("ANNOTATIONS").at(0).Get<AnnotationSet>().value();
  }
  // Trajectory = ground truth, but tick 5 shifted 4 cm sideways.
  Trajectory Perturbed() const {
    Trajectory t;
    for (const RigFrame& f : frames_) {
      Rigid3d pose = *f.world_from_base;
      if (f.tick == 5) pose.translation.y() += 0.04;
      t.entries.push_back({f.timestamp_s, pose});
    }
    return t;
  }
  // The association with `params` (a YAML map's inside) and the node's
  // counters.
  struct Associated {
    InstanceAssociation association;
    std::map<std::string, double> counters;
  };
  StatusOr<Associated> AssociateWithCounters(const AnnotationSet& set,
                                             const std::string& params) const {
    NodeRunner runner("type: annotation/AssociateInstances\nparams: {" +
                      params + "}");
    if (!runner.status().ok()) return runner.status();
    Feed(runner);
    runner.SetSide("ANNOTATIONS", Packet::Make(set));
    runner.SetSide("TRAJECTORY", Packet::Make(Perturbed()));
    RIR_RETURN_IF_ERROR(runner.Run());
    return Associated{
        *runner.Outputs("ASSOCIATION").at(0).Get<InstanceAssociation>().value(),
        runner.counters()};
  }
  StatusOr<InstanceAssociation> Associate(const AnnotationSet& set,
                                          const std::string& params) const {
    RIR_ASSIGN_OR_RETURN(Associated a, AssociateWithCounters(set, params));
    return a.association;
  }
  // Ground-truth ids each global id covers in the annotated images.
  std::map<int32_t, std::set<int32_t>> TruthPerGlobal(
      const AnnotationSet& set, const InstanceAssociation& a) const {
    std::map<int32_t, std::set<int32_t>> out;
    for (const auto& [key, doc] : set.images) {
      RasterizedLabelMe r = RasterizeLabelMe(doc, "doc").value();
      const cv::Mat& truth = frames_[key.tick].labels[0]->ids;
      for (const auto& [local, global] : a.local_to_global.at(key)) {
        // The ground-truth id under most of the polygon's pixels.
        std::map<int32_t, int> votes;
        for (int v = 0; v < truth.rows; ++v) {
          for (int u = 0; u < truth.cols; ++u) {
            if (r.ids.at<int32_t>(v, u) == local)
              ++votes[truth.at<int32_t>(v, u)];
          }
        }
        int32_t best = 0;
        for (const auto& [id, n] : votes) {
          if (best == 0 || n > votes[best]) best = id;
        }
        out[global].insert(best);
      }
    }
    return out;
  }

  Rig rig_;
  std::vector<Box> boxes_;
  std::vector<RigFrame> frames_;
};

TEST_F(AssociationTest, AnnotatorDrawsLocalIdsAndLooseNamesCloseToTruth) {
  AnnotationSet set = Annotate();
  ASSERT_EQ(set.images.size(), 2u);
  for (const auto& [key, doc] : set.images) {
    StatusOr<RasterizedLabelMe> r = RasterizeLabelMe(doc, "doc");
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->labels.size(), 4u);  // two boxes, mug, wall
    const cv::Mat& truth = frames_[key.tick].labels[0]->ids;
    // Every polygon, mapped back, agrees with the truth on >= 95% of its
    // object's pixels (boundary error of about a pixel).
    int agree = 0, total = 0;
    for (int v = 0; v < truth.rows; ++v) {
      for (int u = 0; u < truth.cols; ++u) {
        if (truth.at<int32_t>(v, u) == 0) continue;
        ++total;
        const int32_t local = r->ids.at<int32_t>(v, u);
        if (local == 0) continue;
        const std::string cat =
            CanonicalCategory(r->labels.at(local), set.categories);
        agree +=
            cat == BoxesTruth().instances.at(truth.at<int32_t>(v, u)).category;
      }
    }
    EXPECT_GT(agree, 0.95 * total);
  }
}

TEST_F(AssociationTest, MergeTrapIsAvoidedByOneToOneGreedyPairing) {
  const AnnotationSet set = Annotate();
  StatusOr<InstanceAssociation> ours = Associate(set, "");
  ASSERT_TRUE(ours.ok()) << ours.status();
  EXPECT_EQ(ours->instances.instances.size(), 4u);
  for (const auto& [global, truths] : TruthPerGlobal(set, *ours)) {
    EXPECT_EQ(truths.size(), 1u) << "global " << global << " merges objects";
  }
  for (const auto& [id, info] : ours->instances.instances) {
    EXPECT_EQ(info.movable, info.category != "wall");
  }
  // The trap is real: accepting every pair over 50 px and joining them all
  // merges the boxes.
  StatusOr<InstanceAssociation> naive = Associate(set, kNaive);
  ASSERT_TRUE(naive.ok()) << naive.status();
  EXPECT_LT(naive->instances.instances.size(), 4u);
  // The seen share alone refuses the spill pair: the 4 cm strip is a
  // tenth of what the other view sees of the box.
  StatusOr<InstanceAssociation> share =
      Associate(set, "one_to_one: false, one_per_image: false");
  ASSERT_TRUE(share.ok()) << share.status();
  EXPECT_EQ(share->instances.instances.size(), 4u);
}

// Both annotated images show both boxes as two polygons. Accepting every
// pair over 50 px (one_to_one: false, no seen share) also accepts the
// spill pair; the union, which never makes two polygon groups of one image one
// object, refuses it, and the boxes stay apart.
TEST_F(AssociationTest, UnionNeverJoinsTwoPolygonsOfOneImage) {
  const AnnotationSet set = Annotate();
  StatusOr<Associated> run =
      AssociateWithCounters(set, "one_to_one: false, min_seen_share: 0");
  ASSERT_TRUE(run.ok()) << run.status();
  EXPECT_EQ(run->association.instances.instances.size(), 4u);
  for (const auto& [global, truths] : TruthPerGlobal(set, run->association)) {
    EXPECT_EQ(truths.size(), 1u) << "global " << global << " merges objects";
  }
  ASSERT_TRUE(run->counters.count("refused_pairs"));
  EXPECT_GE(run->counters.at("refused_pairs"), 1);
  EXPECT_EQ(run->counters.at("truth_wrong_links"), 0);
}

// The node's own ground-truth counters agree with the test's count: no
// merged id for the one-to-one pairing, at least one for the naive one.
TEST_F(AssociationTest, TruthCountersReportTheTrap) {
  const AnnotationSet set = Annotate();
  for (const char* params : {"", kNaive}) {
    StatusOr<Associated> run = AssociateWithCounters(set, params);
    ASSERT_TRUE(run.ok()) << run.status();
    int merged = 0;
    for (const auto& [global, truths] : TruthPerGlobal(set, run->association)) {
      merged += truths.size() > 1;
    }
    ASSERT_TRUE(run->counters.count("truth_merged_ids")) << params;
    EXPECT_EQ(run->counters.at("truth_merged_ids"), merged) << params;
    EXPECT_EQ(merged > 0, std::string(params) != "") << params;
    EXPECT_TRUE(run->counters.count("truth_unassociated_polygons"));
  }
}

// The paper's 50 px are pixels of its 640x480 images; these test images are
// 160x120. A mug of 7 x 7 x 10 cm (about 4 x 6 px, drawn since the
// annotator here draws regions from 10 px) cannot co-occur on 50 px. Scaled
// to the image area (the default, 50 x 19200 / 307200 = 3.1 px) its two
// polygons are linked; taken literally (min_pixels_image_area_px: 0) they
// stay apart, and the node says why. Neither merges an object.
TEST_F(AssociationTest, MinPixelsScalesWithTheImageArea) {
  boxes_[2] = Box{{1.9, 0.6, 0.5}, {1.97, 0.67, 0.6}, 3, {30, 30, 30}};
  for (RigFrame& f : frames_) {
    f = RenderFrame(boxes_, rig_, *f.world_from_base, f.tick);
  }
  NodeRunner annotate(
      "type: annotation/SimulatedAnnotator\nparams: {ticks: [0, 5], "
      "min_area_px: 10}");
  Feed(annotate);
  annotate.SetSide("TRUTH", Packet::Make(BoxesTruth()));
  ASSERT_TRUE(annotate.Run().ok());
  const Packet set = annotate.Outputs("ANNOTATIONS").at(0);
  std::map<std::string, std::map<std::string, double>> counters;
  for (const char* params :
       {"", "min_pixels_image_area_px: 0", "min_pixels_image_area_px: 19200"}) {
    NodeRunner runner(std::string("type: annotation/AssociateInstances\n"
                                  "params: {") +
                      params + "}");
    ASSERT_TRUE(runner.status().ok()) << runner.status();
    Feed(runner);
    runner.SetSide("ANNOTATIONS", set);
    ASSERT_TRUE(runner.Run().ok());
    counters[params] = runner.counters();
    const InstanceAssociation a =
        *runner.Outputs("ASSOCIATION").at(0).Get<InstanceAssociation>().value();
    for (const auto& [global, truths] :
         TruthPerGlobal(*set.Get<AnnotationSet>().value(), a)) {
      EXPECT_EQ(truths.size(), 1u) << params << ": global " << global;
    }
  }
  const auto& scaled = counters[""];
  const auto& literal = counters["min_pixels_image_area_px: 0"];
  EXPECT_EQ(scaled.at("truth_unassociated_polygons"), 0);
  EXPECT_EQ(scaled.at("global_instances"), 4);
  EXPECT_EQ(literal.at("truth_unassociated_below_min_pixels"), 2);  // mug
  EXPECT_EQ(literal.at("truth_unassociated_polygons"), 2);
  EXPECT_EQ(literal.at("global_instances"), 5);
  // At the reference area the threshold is min_pixels itself.
  EXPECT_EQ(counters["min_pixels_image_area_px: 19200"], literal);
}

TEST_F(AssociationTest, PropagationIsPreciseWithExactPoses) {
  const AnnotationSet set = Annotate();
  NodeRunner assoc("type: annotation/AssociateInstances");
  Feed(assoc);
  assoc.SetSide("ANNOTATIONS", Packet::Make(set));
  ASSERT_TRUE(assoc.Run().ok());
  NodeRunner prop(
      "type: annotation/PropagateLabels\nparams: {include_annotated: false}");
  Feed(prop);
  prop.SetSide("LABELS", assoc.Outputs("LABELS").at(0));
  Status run = prop.Run();
  ASSERT_TRUE(run.ok()) << run;
  const LabelMapSet& out =
      *prop.Outputs("PROPAGATED").at(0).Get<LabelMapSet>().value();
  ASSERT_EQ(out.ids.size(), 4u);  // ticks 1..4
  OverlapMatcher matcher;
  for (const auto& [key, ids] : out.ids) {
    const RigFrame& f = frames_[key.tick];
    ASSERT_TRUE(matcher.Add(f.labels[0]->ids, f.images[0].depth, ids).ok());
  }
  LabelEvaluator eval(BoxesTruth(), out.instances, matcher.Match());
  LabelScores place;
  for (const auto& [key, ids] : out.ids) {
    const RigFrame& f = frames_[key.tick];
    place += eval.Evaluate(f.labels[0]->ids, f.images[0].depth, ids).value();
  }
  EXPECT_GE(place.instance.precision(), 0.99);
  EXPECT_GE(place.instance.recall(), 0.85);
}

// A sequence read from disk one frame at a time (a source's SEQUENCE)
// and writing the maps as they are made (output_dir) give exactly the maps
// of the same frames held in memory; the records name what was written,
// and the errors name the misuse.
TEST_F(AssociationTest, DiskSequenceMatchesFramesInMemory) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() /
                       ("rir_annot_dataset_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  {
    auto writer = RigSequenceWriter::Create((dir / "seq").string(), rig_);
    ASSERT_TRUE(writer.ok()) << writer.status();
    ASSERT_TRUE((*writer)->WriteInstances(BoxesTruth()).ok());
    for (const RigFrame& f : frames_) ASSERT_TRUE((*writer)->Write(f).ok());
    ASSERT_TRUE((*writer)->Finish().ok());
  }
  // The frames as the disk holds them (depth in mm), for the in-memory run.
  StatusOr<std::unique_ptr<DatasetReader>> reader =
      OpenDataset((dir / "seq").string(), {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  frames_.clear();
  for (int64_t i = 0; i < (*reader)->num_frames(); ++i) {
    frames_.push_back((*reader)->ReadFrame(i).value());
  }
  const Packet disk_sequence = Packet::FromShared<FrameSequence>(
      MakeDatasetSequence(std::move(reader).value(), {}));
  const AnnotationSet set = Annotate();
  NodeRunner assoc("type: annotation/AssociateInstances");
  assoc.SetSide("SEQUENCE", disk_sequence);
  assoc.SetSide("RIG", Packet::Make(rig_));
  assoc.SetSide("ANNOTATIONS", Packet::Make(set));
  Status run = assoc.Run();
  ASSERT_TRUE(run.ok()) << run;
  const Packet labels = assoc.Outputs("LABELS").at(0);

  NodeRunner in_memory("type: annotation/PropagateLabels");
  Feed(in_memory);
  in_memory.SetSide("LABELS", labels);
  ASSERT_TRUE(in_memory.Run().ok());
  const LabelMapSet& expected =
      *in_memory.Outputs("PROPAGATED").at(0).Get<LabelMapSet>().value();
  EXPECT_TRUE(in_memory.Outputs("ARTIFACTS")
                  .at(0)
                  .Get<ArtifactList>()
                  .value()
                  ->items.empty());

  NodeRunner streamed(
      "type: annotation/PropagateLabels\nparams: {"
      "output_dir: " +
      (dir / "out").string() + "}");
  streamed.SetSide("SEQUENCE", disk_sequence);
  streamed.SetSide("RIG", Packet::Make(rig_));
  streamed.SetSide("LABELS", labels);
  run = streamed.Run();
  ASSERT_TRUE(run.ok()) << run;
  const ArtifactList& files =
      *streamed.Outputs("ARTIFACTS").at(0).Get<ArtifactList>().value();
  ASSERT_EQ(files.items.size(), 2u);
  EXPECT_EQ(files.items[0].kind, "labels");
  EXPECT_EQ(files.items[0].path, (dir / "out" / "labels").string());
  EXPECT_EQ(files.items[0].count, static_cast<int64_t>(frames_.size()));
  EXPECT_EQ(files.items[1].kind, "instances");
  EXPECT_EQ(files.items[1].path, (dir / "out" / "instances.yaml").string());
  ASSERT_EQ(expected.ids.size(), frames_.size());
  for (const auto& [key, ids] : expected.ids) {
    const std::string name = ImageKeyName(key, expected.camera_names);
    StatusOr<cv::Mat> disk =
        ReadLabelImage((dir / "out" / "labels" / (name + ".png")).string());
    ASSERT_TRUE(disk.ok()) << disk.status();
    EXPECT_EQ(cv::countNonZero(*disk != ids), 0) << name;
    EXPECT_GT(cv::countNonZero(ids), 0) << name;
  }
  EXPECT_TRUE(fs::exists(dir / "out" / "instances.yaml"));

  // Writing into the sequence itself would overwrite its ground-truth
  // labels: refused, and the labels on disk are untouched.
  const fs::path gt_label = dir / "seq" / "labels" / "cam0" / "000000.png";
  const auto gt_before = fs::last_write_time(gt_label);
  NodeRunner into_seq(
      "type: annotation/PropagateLabels\nparams: {"
      "output_dir: " +
      (dir / "seq").string() + "}");
  into_seq.SetSide("SEQUENCE", disk_sequence);
  into_seq.SetSide("RIG", Packet::Make(rig_));
  into_seq.SetSide("LABELS", labels);
  run = into_seq.Run();
  EXPECT_FALSE(run.ok());
  EXPECT_NE(run.ToString().find("param output_dir"), std::string::npos) << run;
  EXPECT_NE(run.ToString().find("rig sequence"), std::string::npos) << run;
  EXPECT_EQ(fs::last_write_time(gt_label), gt_before);

  // A RIG of other cameras than the sequence's is refused, naming both.
  Rig renamed = rig_;
  renamed.cameras[0].name = "front";
  NodeRunner other_rig("type: annotation/PropagateLabels");
  other_rig.SetSide("SEQUENCE", disk_sequence);
  other_rig.SetSide("RIG", Packet::Make(renamed));
  other_rig.SetSide("LABELS", labels);
  run = other_rig.Run();
  EXPECT_FALSE(run.ok());
  EXPECT_NE(run.ToString().find("RIG has cameras [front]"), std::string::npos)
      << run;
  EXPECT_NE(run.ToString().find("have [cam0]"), std::string::npos) << run;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rir::annotation
