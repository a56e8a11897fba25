// ValidateGraph: one test per error kind (message and line), all errors at
// once, topological order, resolved params.

#include <gtest/gtest.h>

#include <filesystem>

#include "engine/runtime/graph.h"
#include "engine/runtime/graph_test_diagnostics.h"
#include "engine/runtime/graph_test_nodes.h"

namespace rir {
namespace {

class GraphValidationTest : public ::testing::Test {
 protected:
  void SetUp() override { testing::RegisterTestNodes(&registry_); }

  // Parses and validates; parse errors fail the test (they belong to
  // graph_parse_test).
  ValidatedGraph Validate(const std::string& yaml,
                          const std::vector<std::string>& sets = {}) {
    Diagnostics parse;
    config_ = ParseGraphString(yaml, "g.yaml", &parse);
    ApplyOverrides(sets, &config_, &parse);
    EXPECT_TRUE(parse.empty()) << parse.ToString();
    diags_ = Diagnostics();
    return ValidateGraph(config_, registry_, &diags_);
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

constexpr char kChain[] = R"(nodes:
  - name: write
    type: test/Write
    inputs: {IN: scaled}
    params: {folder: out}
  - name: scale
    type: test/Scale
    inputs: {IN: raw}
    outputs: {OUT: scaled}
  - name: numbers
    type: test/Numbers
    outputs: {OUT: raw}
  - name: other
    type: test/Numbers
    outputs: {OUT: more}
)";

TEST_F(GraphValidationTest, ValidGraphIsSortedStably) {
  ValidatedGraph g = Validate(kChain);
  ASSERT_TRUE(diags_.empty()) << diags_.ToString();
  ASSERT_EQ(g.nodes.size(), 4u);
  // Among ready nodes the earliest in the file goes first: "numbers" before
  // "other", and what "numbers" makes ready ("scale", then "write") comes
  // before "other" too, since they are earlier in the file.
  std::vector<std::string> order;
  for (const ValidatedNode& n : g.nodes) order.push_back(n.config->name);
  EXPECT_EQ(order,
            (std::vector<std::string>{"numbers", "scale", "write", "other"}));
  EXPECT_EQ(g.producers.at("raw"), std::make_pair(0, std::string("OUT")));
  EXPECT_EQ(g.producers.at("scaled"), std::make_pair(1, std::string("OUT")));
  EXPECT_EQ(g.producers.at("more"), std::make_pair(3, std::string("OUT")));
  ASSERT_EQ(g.nodes[1].entry->contract.type, "test/Scale");
  EXPECT_DOUBLE_EQ(g.nodes[1].params.GetDouble("factor"), 2.0);
}

TEST_F(GraphValidationTest, UnknownNodeTypeListsTypesAndClosest) {
  Validate("nodes:\n  - name: n\n    type: test/Numbrs\n");
  EXPECT_TRUE(OneError(
      3, {"unknown node type 'test/Numbrs'", "did you mean 'test/Numbers'?",
          "loaded types: test/Negate, test/Numbers"}));
}

TEST_F(GraphValidationTest, DuplicateNodeName) {
  Validate(
      "nodes:\n  - name: n\n    type: test/Numbers\n"
      "  - name: n\n    type: test/Numbers\n");
  EXPECT_TRUE(OneError(4, {"duplicate node name 'n'", "g.yaml:2:5"}));
}

TEST_F(GraphValidationTest, UnknownPortListsPorts) {
  Validate(
      "nodes:\n  - name: n\n    type: test/Numbers\n    outputs: {OUT: a}\n"
      "  - name: s\n    type: test/Scale\n    inputs: {IN: a, OFSET: a}\n");
  EXPECT_TRUE(
      OneError(7, {"node 's' (test/Scale) has no input port OFSET",
                   "did you mean OFFSET?", "its input ports: IN, OFFSET"}));
}

TEST_F(GraphValidationTest, RequiredInputNotConnected) {
  Validate("nodes:\n  - name: s\n    type: test/Scale\n");
  EXPECT_TRUE(OneError(2, {"node 's' (test/Scale)", "required input port IN",
                           "std.double", "is not connected"}));
}

TEST_F(GraphValidationTest, StreamWithoutProducer) {
  Validate(
      "nodes:\n  - name: n\n    type: test/Numbers\n    outputs: {OUT: raw}\n"
      "  - name: s\n    type: test/Scale\n    inputs: {IN: rwa}\n");
  EXPECT_TRUE(OneError(7, {"input IN reads stream 'rwa', which no node "
                           "produces",
                           "did you mean 'raw'?"}));
}

TEST_F(GraphValidationTest, StreamWithTwoProducersNamesBoth) {
  Validate(
      "nodes:\n  - name: a\n    type: test/Numbers\n    outputs: {OUT: x}\n"
      "  - name: b\n    type: test/Numbers\n    outputs: {OUT: x}\n");
  EXPECT_TRUE(OneError(
      7, {"stream 'x' has two producers: 'a'.OUT", "g.yaml:4", "and 'b'.OUT"}));
}

TEST_F(GraphValidationTest, TypeMismatchNamesBothTypes) {
  Validate(
      "nodes:\n  - name: n\n    type: test/Numbers\n    outputs: {OUT: x}\n"
      "  - name: u\n    type: test/Upper\n    inputs: {TEXT: x}\n");
  EXPECT_TRUE(
      OneError(7, {"type mismatch on stream 'x'", "'n'.OUT produces std.double",
                   "'u'.TEXT expects std.string"}));
}

TEST_F(GraphValidationTest, AnyTypeMatchesEverything) {
  Validate(
      "nodes:\n  - name: n\n    type: test/Numbers\n    outputs: {OUT: x}\n"
      "  - name: w\n    type: test/Write\n    inputs: {IN: x}\n"
      "    params: {folder: out}\n");
  EXPECT_TRUE(diags_.empty()) << diags_.ToString();
}

TEST_F(GraphValidationTest, StreamIntoSidePortAndReverse) {
  Validate(
      "nodes:\n  - name: n\n    type: test/Numbers\n    outputs: {OUT: x}\n"
      "  - name: s\n    type: test/Scale\n    inputs: {IN: x, OFFSET: x}\n"
      "  - name: neg\n    type: test/Negate\n    inputs: {IN: x}\n");
  ASSERT_EQ(diags_.items().size(), 2u) << diags_.ToString();
  EXPECT_EQ(diags_.items()[0].where.line, 7);
  EXPECT_NE(diags_.items()[0].message.find(
                "input OFFSET is a side port of std.double"),
            std::string::npos);
  EXPECT_NE(diags_.items()[0].message.find("a stream port of std.double"),
            std::string::npos);
  EXPECT_EQ(diags_.items()[1].where.line, 10);
  EXPECT_NE(diags_.items()[1].message.find("node 'neg' (test/Negate): input "
                                           "IN is a side port"),
            std::string::npos);
}

TEST_F(GraphValidationTest, CycleNamesNodesInOrder) {
  Validate(
      "nodes:\n"
      "  - name: n\n    type: test/Numbers\n    outputs: {OUT: x}\n"
      "  - name: a\n    type: test/Negate\n    inputs: {IN: c}\n"
      "    outputs: {OUT: b}\n"
      "  - name: b\n    type: test/Negate\n    inputs: {IN: b}\n"
      "    outputs: {OUT: c}\n");
  EXPECT_TRUE(OneError(5, {"cycle: 'a' -> 'b' -> 'a'"}));
}

TEST_F(GraphValidationTest, SelfLoopIsACycle) {
  Validate(
      "nodes:\n  - name: a\n    type: test/Negate\n    inputs: {IN: v}\n"
      "    outputs: {OUT: v}\n");
  EXPECT_TRUE(OneError(2, {"cycle: 'a' -> 'a'"}));
}

TEST_F(GraphValidationTest, UnknownParamSuggestsClosest) {
  Validate(
      "nodes:\n  - name: n\n    type: test/Numbers\n"
      "    params: {cuont: 3}\n");
  EXPECT_TRUE(
      OneError(4, {"node 'n' (test/Numbers) has no parameter 'cuont'",
                   "did you mean 'count'?", "its parameters: count, start"}));
}

TEST_F(GraphValidationTest, BadParamValueNamesNodeParamValueAndRule) {
  Validate(
      "nodes:\n  - name: n\n    type: test/Numbers\n    outputs: {OUT: x}\n"
      "  - name: s\n    type: test/Scale\n    inputs: {IN: x}\n"
      "    params:\n      mode: mull\n      factor: -3\n");
  ASSERT_EQ(diags_.items().size(), 2u) << diags_.ToString();
  EXPECT_EQ(diags_.items()[0].where.line, 9);
  EXPECT_NE(diags_.items()[0].message.find(
                "node 's' (test/Scale): mode = mull violates mode in {mul, "
                "add}"),
            std::string::npos);
  EXPECT_EQ(diags_.items()[1].where.line, 10);
  EXPECT_NE(diags_.items()[1].message.find(
                "node 's' (test/Scale): factor = -3 violates factor >= 0"),
            std::string::npos);
}

TEST_F(GraphValidationTest, RequiredParamMissing) {
  Validate(
      "nodes:\n  - name: n\n    type: test/Numbers\n    outputs: {OUT: x}\n"
      "  - name: w\n    type: test/Write\n    inputs: {IN: x}\n");
  EXPECT_TRUE(OneError(5, {"node 'w' (test/Write): required parameter "
                           "'folder' is not set"}));
}

TEST_F(GraphValidationTest, StreamNodeCannotReadCollectorSideOutput) {
  Validate(
      "nodes:\n"
      "  - name: n\n    type: test/Numbers\n    outputs: {OUT: x}\n"
      "  - name: sum\n    type: test/Sum\n    inputs: {IN: x}\n"
      "    outputs: {TOTAL: total}\n"
      "  - name: neg\n    type: test/Negate\n    inputs: {IN: total}\n"
      "    outputs: {OUT: minus_total}\n"
      "  - name: s\n    type: test/Scale\n"
      "    inputs: {IN: x, OFFSET: minus_total}\n");
  EXPECT_TRUE(OneError(15, {"node 's' (test/Scale) is a stream node",
                            "side input OFFSET reads 'minus_total'",
                            "after collector 'sum' ran"}));
}

TEST_F(GraphValidationTest, SideNodeMayReadCollectorOutput) {
  Validate(
      "nodes:\n"
      "  - name: n\n    type: test/Numbers\n    outputs: {OUT: x}\n"
      "  - name: sum\n    type: test/Sum\n    inputs: {IN: x}\n"
      "    outputs: {TOTAL: total}\n"
      "  - name: neg\n    type: test/Negate\n    inputs: {IN: total}\n");
  EXPECT_TRUE(diags_.empty()) << diags_.ToString();
}

TEST_F(GraphValidationTest, SetOfUnknownParamIsReported) {
  Validate(kChain, {"scale.factr=2"});
  ASSERT_EQ(diags_.items().size(), 1u) << diags_.ToString();
  const Diagnostic& d = diags_.items()[0];
  EXPECT_EQ(d.where.file, "<command line>");
  EXPECT_NE(d.message.find("--set scale.factr=2: node 'scale' (test/Scale) "
                           "has no parameter 'factr'; did you mean 'factor'?"),
            std::string::npos)
      << d.message;
}

TEST_F(GraphValidationTest, SetOverridesNodeParamAndArg) {
  const std::string yaml = std::string("args: {n: 5}\n") + kChain +
                           "    params: {count: \"${n}\"}\n";
  ValidatedGraph g = Validate(yaml, {"scale.factor=0.25", "n=9"});
  ASSERT_TRUE(diags_.empty()) << diags_.ToString();
  auto resolved = g.ResolvedParams();
  EXPECT_EQ(resolved["scale"]["factor"], "0.25");
  EXPECT_EQ(resolved["scale"]["mode"], "mul");
  EXPECT_EQ(resolved["other"]["count"], "9");
  EXPECT_EQ(resolved["numbers"]["count"], "3");
}

TEST_F(GraphValidationTest, BadSetValueIsReported) {
  Validate(kChain, {"scale.factor=lots"});
  ASSERT_EQ(diags_.items().size(), 1u) << diags_.ToString();
  EXPECT_NE(diags_.items()[0].message.find(
                "--set scale.factor=lots: node 'scale' (test/Scale): factor "
                "= lots is not a number"),
            std::string::npos)
      << diags_.items()[0].message;
}

TEST_F(GraphValidationTest, RelativePathsResolveAgainstGraphFolder) {
  Diagnostics parse;
  config_ = ParseGraphString(
      "args: {out: results}\nnodes:\n  - name: n\n    type: test/Numbers\n"
      "    outputs: {OUT: x}\n  - name: w\n    type: test/Write\n"
      "    inputs: {IN: x}\n    params: {folder: \"${out}/w\"}\n",
      "graphs/sub/g.yaml", &parse);
  ASSERT_TRUE(parse.empty()) << parse.ToString();
  ValidatedGraph from_file = ValidateGraph(config_, registry_, &diags_);
  ASSERT_TRUE(diags_.empty()) << diags_.ToString();
  EXPECT_EQ(from_file.nodes[1].params.GetString("folder"),
            "graphs/sub/results/w");
  // An arg set on the command line is relative to the current directory.
  ApplyOverrides({"out=here"}, &config_, &parse);
  ValidatedGraph from_cli = ValidateGraph(config_, registry_, &diags_);
  ASSERT_TRUE(diags_.empty()) << diags_.ToString();
  EXPECT_EQ(from_cli.nodes[1].params.GetString("folder"), "here/w");
}

TEST_F(GraphValidationTest, ReportsAllErrorsAtOnceInFileOrder) {
  Validate(R"(nodes:
  - name: n
    type: test/Numbers
    outputs: {OUT: x}
    params: {count: 1.5}
  - name: s
    type: test/Scal
    inputs: {IN: x}
  - name: n
    type: test/Upper
    inputs: {TEXT: x}
  - name: w
    type: test/Write
    inputs: {IN: nothing}
    params: {folder: out, weights: [1, -2]}
)");
  ASSERT_EQ(diags_.items().size(), 6u) << diags_.ToString();
  const std::vector<int> lines = {5, 7, 9, 11, 14, 15};
  const std::vector<std::string> needles = {
      "count = 1.5 is not an integer",
      "unknown node type 'test/Scal'",
      "duplicate node name 'n'",
      "type mismatch on stream 'x'",
      "reads stream 'nothing'",
      "weights[1] = -2 violates weights[i] >= 0"};
  for (size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(diags_.items()[i].where.line, lines[i]) << diags_.ToString();
    EXPECT_NE(diags_.items()[i].message.find(needles[i]), std::string::npos)
        << diags_.items()[i].ToString();
  }
}

}  // namespace
}  // namespace rir
