// The data-flow checks of ValidateGraph (graph_dataflow.h): lineage of
// inputs combined with a sequence, and the artifact kinds an input needs.
// Each error is one diagnostic at the input's line.

#include <gtest/gtest.h>

#include <string>

#include "engine/runtime/graph.h"
#include "engine/runtime/graph_test_diagnostics.h"
#include "engine/runtime/graph_test_nodes.h"
#include "engine/runtime/node.h"
#include "engine/runtime/node_registry.h"

namespace rir {
namespace {

// A source of frames (a stream) and of their re-readable sequence (side).
class Frames : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Frames", "Frames and their sequence.");
    c.Output(StreamPort<double>("FRAMES", "frames"));
    c.Output(SidePort<std::string>("SEQUENCE", "the frames again"));
    return c;
  }
  Status Process(NodeContext&) override { return Status::Stop(); }
};

// A collector that makes a trajectory of a stream (as SfM does).
class Fit : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Fit", "A trajectory of the frames.");
    c.Input(StreamPort<double>("FRAMES", "frames").Collect());
    c.Output(SidePort<double>("TRAJECTORY", "poses"));
    return c;
  }
  Status Process(NodeContext&) override { return Status::Ok(); }
};

// Reads a trajectory from a file: a root of its own unless SEQUENCE is
// connected (as annotation/ReadSfm).
class ReadPoses : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/ReadPoses", "A trajectory from disk.");
    c.Input(SidePort<std::string>("SEQUENCE", "the frames").Optional());
    c.Output(SidePort<double>("TRAJECTORY", "poses"));
    return c;
  }
  Status Process(NodeContext&) override { return Status::Ok(); }
};

// A second pass over the frames with poses; writes files and lists them.
class SecondPass : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/SecondPass", "Reads the sequence again.");
    c.Input(SidePort<std::string>("SEQUENCE", "the frames"));
    c.Input(SidePort<double>("TRAJECTORY", "poses")
                .Optional()
                .SameSourceAs("SEQUENCE"));
    c.Output(SidePort<std::string>("ARTIFACTS", "files written")
                 .Artifacts({"labels", "instances"}));
    c.Output(SidePort<std::string>("PICTURE", "a picture written")
                 .Artifacts({"top_view"}));
    return c;
  }
  Status Process(NodeContext&) override { return Status::Ok(); }
};

class Manifest : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Manifest", "Lists the files last.");
    c.Input(SidePort<std::string>("LABELS", "label records")
                .Artifacts({"labels", "instances"}));
    c.Input(SidePort<std::string>("TOP_VIEW", "picture record")
                .Optional()
                .Artifacts({"top_view"}));
    return c;
  }
  Status Process(NodeContext&) override { return Status::Ok(); }
};

class DataflowTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (Status s :
         {registry_.Register<Frames>(), registry_.Register<Fit>(),
          registry_.Register<ReadPoses>(), registry_.Register<SecondPass>(),
          registry_.Register<Manifest>()}) {
      ASSERT_TRUE(s.ok()) << s;
    }
  }

  const Diagnostics& Validate(const std::string& yaml) {
    Diagnostics parse;
    config_ = ParseGraphString(yaml, "g.yaml", &parse);
    EXPECT_TRUE(parse.empty()) << parse.ToString();
    diags_ = Diagnostics();
    ValidateGraph(config_, registry_, &diags_);
    return diags_;
  }

  // Exactly one diagnostic, at `line`, containing every needle.
  ::testing::AssertionResult OneError(int line,
                                      const std::vector<std::string>& needles) {
    return testing::OneDiagnostic(diags_, line, needles);
  }

  NodeRegistry registry_;
  GraphConfig config_;
  Diagnostics diags_;
};

// The shipped shape: one source, SfM on its stream, the second pass on its
// sequence, the manifest on the records.
constexpr char kGood[] = R"(nodes:
  - name: frames
    type: test/Frames
    outputs: {FRAMES: frames, SEQUENCE: sequence}
  - name: sfm
    type: test/Fit
    inputs: {FRAMES: frames}
    outputs: {TRAJECTORY: poses}
  - name: pass
    type: test/SecondPass
    inputs: {SEQUENCE: sequence, TRAJECTORY: poses}
    outputs: {ARTIFACTS: label_files, PICTURE: picture}
  - name: manifest
    type: test/Manifest
    inputs: {LABELS: label_files, TOP_VIEW: picture}
)";

TEST_F(DataflowTest, TheShippedShapePasses) {
  EXPECT_TRUE(Validate(kGood).empty()) << diags_.ToString();
}

TEST_F(DataflowTest, UnconnectedSequenceIsNamedWithItsLine) {
  std::string yaml = kGood;
  yaml.replace(yaml.find("{SEQUENCE: sequence, TRAJECTORY: poses}"),
               std::string("{SEQUENCE: sequence, TRAJECTORY: poses}").size(),
               "{TRAJECTORY: poses}");
  Validate(yaml);
  EXPECT_TRUE(OneError(
      9, {"node 'pass'", "required input port SEQUENCE", "not connected"}));
}

// The trajectory of one source combined with the sequence of another.
TEST_F(DataflowTest, TrajectoryOfAnotherSourceIsRefused) {
  const std::string yaml = std::string(kGood) + R"(  - name: other
    type: test/Frames
    outputs: {FRAMES: other_frames, SEQUENCE: other_sequence}
  - name: other_pass
    type: test/SecondPass
    inputs: {SEQUENCE: other_sequence, TRAJECTORY: poses}
)";
  Validate(yaml);
  EXPECT_TRUE(OneError(
      21,
      {"node 'other_pass' (test/SecondPass)", "input TRAJECTORY (from 'sfm')",
       "descends from 'frames'", "SEQUENCE comes from 'other'"}));
  EXPECT_EQ(diags_.items()[0].where.file, "g.yaml");
}

// Poses read from disk descend from no source unless the reader takes the
// sequence: then they are the sequence's.
TEST_F(DataflowTest, PosesFromDiskNeedTheSequence) {
  constexpr char kFromDisk[] = R"(nodes:
  - name: frames
    type: test/Frames
    outputs: {SEQUENCE: sequence}
  - name: poses
    type: test/ReadPoses
    outputs: {TRAJECTORY: poses}
  - name: pass
    type: test/SecondPass
    inputs: {SEQUENCE: sequence, TRAJECTORY: poses}
)";
  Validate(kFromDisk);
  EXPECT_TRUE(
      OneError(10, {"input TRAJECTORY (from 'poses')", "descends from 'poses'",
                    "SEQUENCE comes from 'frames'"}));
  std::string fixed = kFromDisk;
  fixed.replace(fixed.find("    outputs: {TRAJECTORY: poses}"), 0,
                "    inputs: {SEQUENCE: sequence}\n");
  EXPECT_TRUE(Validate(fixed).empty()) << diags_.ToString();
}

// A manifest input wired to records of other kinds, and one left out.
TEST_F(DataflowTest, ArtifactKindsAreChecked) {
  std::string yaml = kGood;
  yaml.replace(yaml.find("{LABELS: label_files, TOP_VIEW: picture}"),
               std::string("{LABELS: label_files, TOP_VIEW: picture}").size(),
               "{LABELS: picture, TOP_VIEW: picture}");
  Validate(yaml);
  EXPECT_TRUE(OneError(15, {"node 'manifest' (test/Manifest)", "input LABELS",
                            "needs artifact records of kind labels, instances",
                            "'pass'.PICTURE lists only top_view",
                            "missing: labels, instances"}));
  yaml = kGood;
  yaml.replace(yaml.find("{LABELS: label_files, TOP_VIEW: picture}"),
               std::string("{LABELS: label_files, TOP_VIEW: picture}").size(),
               "{TOP_VIEW: picture}");
  Validate(yaml);
  EXPECT_TRUE(OneError(13, {"node 'manifest'", "required input port LABELS"}));
}

}  // namespace
}  // namespace rir
