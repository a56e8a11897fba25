// Parsing graph files: shape, YAML errors, unknown keys, ${arg}, --set.

#include <gtest/gtest.h>

#include "engine/runtime/graph.h"
#include "engine/runtime/graph_test_nodes.h"

namespace rir {
namespace {

// The message of the only diagnostic, checking there is exactly one at
// `line`.
::testing::AssertionResult OneErrorAt(const Diagnostics& diags, int line,
                                      const std::string& needle) {
  if (diags.items().size() != 1) {
    return ::testing::AssertionFailure()
           << "expected 1 diagnostic, got " << diags.items().size() << ":\n"
           << diags.ToString();
  }
  const Diagnostic& d = diags.items()[0];
  if (d.where.line != line) {
    return ::testing::AssertionFailure()
           << "expected line " << line << ": " << d.ToString();
  }
  if (d.message.find(needle) == std::string::npos) {
    return ::testing::AssertionFailure()
           << "expected '" << needle << "' in: " << d.ToString();
  }
  return ::testing::AssertionSuccess();
}

constexpr char kGraph[] = R"(graph: demo
description: Numbers, scaled.
plugins: [test]
args:
  count: {default: 4, doc: "how many"}
  out: results
nodes:
  - name: numbers
    type: test/Numbers
    outputs: {OUT: raw}
    params: {count: "${count}", start: 1.5}
  - name: scale
    type: test/Scale
    inputs: {IN: raw}
    outputs: {OUT: scaled}
    params:
      factor: 3
    on_error: drop_tick
  - name: write
    type: test/Write
    inputs: {IN: scaled}
    params: {folder: "${out}/numbers", weights: [1, 2.5], tags: [a, "b c"]}
)";

TEST(GraphParseTest, ReadsEveryField) {
  Diagnostics diags;
  GraphConfig g = ParseGraphString(kGraph, "demo.yaml", &diags);
  ASSERT_TRUE(diags.empty()) << diags.ToString();
  EXPECT_EQ(g.file, "demo.yaml");
  EXPECT_EQ(g.name, "demo");
  EXPECT_EQ(g.description, "Numbers, scaled.");
  EXPECT_EQ(g.plugins, std::vector<std::string>{"test"});
  ASSERT_EQ(g.args.size(), 2u);
  EXPECT_EQ(g.args["count"].value, "4");
  EXPECT_EQ(g.args["count"].doc, "how many");
  EXPECT_EQ(g.args["count"].where.line, 5);
  EXPECT_EQ(g.args["out"].value, "results");
  ASSERT_EQ(g.nodes.size(), 3u);
  const NodeConfig& numbers = g.nodes[0];
  EXPECT_EQ(numbers.name, "numbers");
  EXPECT_EQ(numbers.type, "test/Numbers");
  EXPECT_EQ(numbers.where.line, 8);
  EXPECT_EQ(numbers.where.col, 5);
  EXPECT_EQ(numbers.type_where.line, 9);
  EXPECT_EQ(numbers.outputs.at("OUT"), "raw");
  EXPECT_EQ(numbers.output_locations.at("OUT").line, 10);
  EXPECT_EQ(numbers.params.at("count").text, "4");
  EXPECT_EQ(numbers.params.at("count").raw_text, "${count}");
  EXPECT_EQ(numbers.params.at("start").text, "1.5");
  EXPECT_EQ(numbers.on_error, OnError::kFail);
  const NodeConfig& scale = g.nodes[1];
  EXPECT_EQ(scale.inputs.at("IN"), "raw");
  EXPECT_EQ(scale.input_locations.at("IN").line, 14);
  EXPECT_EQ(scale.params.at("factor").text, "3");
  EXPECT_EQ(scale.params.at("factor").where.line, 17);
  EXPECT_EQ(scale.on_error, OnError::kDropTick);
  const NodeConfig& write = g.nodes[2];
  EXPECT_EQ(write.params.at("folder").text, "results/numbers");
  EXPECT_EQ(write.params.at("weights").text, "[1, 2.5]");
}

TEST(GraphParseTest, YamlSyntaxErrorHasItsLine) {
  Diagnostics diags;
  ParseGraphString("graph: x\nnodes:\n  - name: a\n    type: [unclosed\n",
                   "bad.yaml", &diags);
  ASSERT_EQ(diags.items().size(), 1u) << diags.ToString();
  const Diagnostic& d = diags.items()[0];
  EXPECT_NE(d.message.find("YAML syntax error"), std::string::npos);
  // yaml-cpp reports the end of the unclosed flow sequence (line 5, 0-based
  // 4); what matters is that it is the 1-based line yaml-cpp means.
  EXPECT_GE(d.where.line, 4);
  EXPECT_EQ(d.ToString().rfind("bad.yaml:", 0), 0u) << d.ToString();
}

// A node with an empty name was left out of validation and of the run
// without a word (found by fuzz/graph_fuzz.cc).
TEST(GraphParseTest, EmptyNodeNameIsAnError) {
  for (const char* name : {"\"\"", "", "!"}) {
    Diagnostics diags;
    ParseGraphString(
        std::string("nodes:\n  - name: ") + name + "\n    type: test/Numbers\n",
        "g.yaml", &diags);
    EXPECT_TRUE(OneErrorAt(diags, 2, "node name is empty")) << name;
  }
}

// yaml-cpp refuses nesting past a fixed depth with only "bad file"; the
// message says that the nesting is too deep and what the limit is.
TEST(GraphParseTest, DeepNestingNamesTheFileAndTheLimit) {
  for (const bool block : {false, true}) {
    std::string deep;
    if (block) {
      // 2,000 nested block maps under a node's params.
      for (int i = 0; i < 2000; ++i) {
        deep += std::string(6 + 2 * i, ' ') + "k" + std::to_string(i) + ":\n";
      }
      deep =
          "graph: deep\nnodes:\n  - name: a\n    type: test/Numbers\n"
          "    params:\n" +
          deep;
    } else {
      // 2,000 nested flow lists as a parameter value.
      deep =
          "graph: deep\nnodes:\n  - {name: a, type: test/Numbers, params: "
          "{count: " +
          std::string(2000, '[') + std::string(2000, ']') + "}}\n";
    }
    Diagnostics diags;
    ParseGraphString(deep, "deep.yaml", &diags);
    ASSERT_EQ(diags.items().size(), 1u) << diags.ToString();
    const std::string text = diags.items()[0].ToString();
    EXPECT_EQ(text.rfind("deep.yaml:", 0), 0u) << text;
    EXPECT_NE(text.find("nested too deeply"), std::string::npos) << text;
    EXPECT_NE(text.find("nesting level 500"), std::string::npos) << text;
    EXPECT_EQ(text.find("bad file"), std::string::npos) << text;
  }
}

TEST(GraphParseTest, UnknownTopLevelKeySuggestsClosest) {
  Diagnostics diags;
  ParseGraphString("graph: x\nnodez: []\nnodes: []\n", "g.yaml", &diags);
  EXPECT_TRUE(OneErrorAt(diags, 2,
                         "unknown key 'nodez' in the graph; did "
                         "you mean 'nodes'?"));
}

TEST(GraphParseTest, UnknownNodeKeySuggestsClosest) {
  Diagnostics diags;
  ParseGraphString(
      "nodes:\n  - name: a\n    type: test/Numbers\n    param: {count: 1}\n",
      "g.yaml", &diags);
  EXPECT_TRUE(OneErrorAt(diags, 4,
                         "unknown key 'param' in node 'a'; did you "
                         "mean 'params'?"));
}

TEST(GraphParseTest, MissingNameAndType) {
  Diagnostics diags;
  ParseGraphString("nodes:\n  - type: test/Numbers\n  - name: b\n", "g.yaml",
                   &diags);
  ASSERT_EQ(diags.items().size(), 2u) << diags.ToString();
  EXPECT_EQ(diags.items()[0].where.line, 2);
  EXPECT_NE(diags.items()[0].message.find("has no 'name'"), std::string::npos);
  EXPECT_EQ(diags.items()[1].where.line, 3);
  EXPECT_NE(diags.items()[1].message.find("node 'b' has no 'type'"),
            std::string::npos);
}

TEST(GraphParseTest, DuplicateKeysAreErrors) {
  Diagnostics diags;
  ParseGraphString("nodes:\n  - name: a\n    type: test/Numbers\n    name: b\n",
                   "g.yaml", &diags);
  EXPECT_TRUE(OneErrorAt(diags, 4, "key 'name' appears twice in node 'a'"));
}

TEST(GraphParseTest, MapAsParamValueIsAnError) {
  Diagnostics diags;
  ParseGraphString(
      "nodes:\n  - name: w\n    type: test/Write\n"
      "    params:\n      folder: {a: 1}\n",
      "g.yaml", &diags);
  EXPECT_TRUE(OneErrorAt(diags, 5, "node 'w': parameter folder is a map"));
}

// Malformed shapes never crash and always point at a line.
TEST(GraphParseTest, MalformedShapesAreReportedWithLines) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"nodes: [1, 2]\n", "a node entry must be a map"},
      {"nodes:\n  - name: [a]\n    type: test/Numbers\n",
       "node name must be a single value, not a list"},
      {"nodes:\n  - name: a\n    type: {x: 1}\n",
       "type must be a single value, not a map"},
      {"nodes:\n  - name: a\n    type: t\n    inputs: [A]\n",
       "input must be a map PORT: stream"},
      {"nodes:\n  - name: a\n    type: t\n    outputs: {OUT: }\n",
       "output port OUT names no stream"},
      {"args: [a]\nnodes: []\n", "args must be a map"},
      {"nodes: {}\n", "nodes must be a list"},
      {"- a\n- b\n", "a graph file must be a YAML map"},
      {"graph: x\n", "the graph has no 'nodes'"},
      {"nodes:\n\t- name: a\n", "YAML syntax error"},
  };
  for (const auto& [yaml, needle] : cases) {
    Diagnostics diags;
    ParseGraphString(yaml, "g.yaml", &diags);
    ASSERT_FALSE(diags.empty()) << yaml;
    EXPECT_GT(diags.items()[0].where.line, 0) << yaml;
    EXPECT_NE(diags.ToString().find(needle), std::string::npos)
        << yaml << "\n"
        << diags.ToString();
  }
  Diagnostics empty;
  ParseGraphString("  \n", "g.yaml", &empty);
  EXPECT_TRUE(OneErrorAt(empty, 0, "the graph file is empty"));
}

TEST(GraphParseTest, BadOnErrorListsChoices) {
  Diagnostics diags;
  ParseGraphString(
      "nodes:\n  - name: a\n    type: test/Numbers\n    on_error: skip\n",
      "g.yaml", &diags);
  EXPECT_TRUE(OneErrorAt(
      diags, 4, "on_error = skip violates on_error in {fail, drop_tick}"));
}

TEST(GraphParseTest, UnknownArgInSubstitutionHasLocation) {
  Diagnostics diags;
  ParseGraphString(
      "args: {input: data}\nnodes:\n  - name: a\n    type: test/Write\n"
      "    params: {folder: \"${inptu}/x\"}\n",
      "g.yaml", &diags);
  EXPECT_TRUE(OneErrorAt(diags, 5, "unknown graph argument ${inptu}"));
  EXPECT_NE(diags.items()[0].message.find("did you mean ${input}?"),
            std::string::npos);
}

TEST(GraphParseTest, SubstitutionKeepsDollarsAndJoinsText) {
  Diagnostics diags;
  GraphConfig g = ParseGraphString(
      "args: {a: x, b: y}\nnodes:\n  - name: n\n    type: test/Write\n"
      "    params: {folder: \"${a}-${b}/$$1/$c\"}\n",
      "g.yaml", &diags);
  ASSERT_TRUE(diags.empty()) << diags.ToString();
  EXPECT_EQ(g.nodes[0].params.at("folder").text, "x-y/$1/$c");
}

TEST(GraphParseTest, OverridesSetArgsThenSubstitute) {
  Diagnostics diags;
  GraphConfig g = ParseGraphString(kGraph, "demo.yaml", &diags);
  ApplyOverrides({"out=/tmp/run", "scale.factor=0.5", "count=7"}, &g, &diags);
  ASSERT_TRUE(diags.empty()) << diags.ToString();
  EXPECT_EQ(g.args["out"].value, "/tmp/run");
  EXPECT_TRUE(g.args["out"].from_command_line);
  EXPECT_EQ(g.nodes[0].params.at("count").text, "7");
  EXPECT_EQ(g.nodes[2].params.at("folder").text, "/tmp/run/numbers");
  EXPECT_TRUE(g.nodes[2].params.at("folder").relative_to_cwd);
  const ParamSetting& factor = g.nodes[1].params.at("factor");
  EXPECT_EQ(factor.text, "0.5");
  EXPECT_TRUE(factor.from_command_line);
  // Untouched settings keep their file location.
  EXPECT_EQ(g.nodes[0].params.at("start").where.line, 11);
  EXPECT_FALSE(g.nodes[0].params.at("start").relative_to_cwd);
}

TEST(GraphParseTest, OverridesReportUnknownArgNodeAndMalformed) {
  Diagnostics diags;
  GraphConfig g = ParseGraphString(kGraph, "demo.yaml", &diags);
  ApplyOverrides({"cont=1", "scal.factor=2", "nonsense"}, &g, &diags);
  ASSERT_EQ(diags.items().size(), 3u) << diags.ToString();
  EXPECT_NE(diags.items()[0].message.find(
                "--set cont=1: unknown graph argument 'cont'; did you mean "
                "'count'?"),
            std::string::npos);
  EXPECT_NE(diags.items()[1].message.find(
                "--set scal.factor=2: unknown node 'scal'; did you mean "
                "'scale'?"),
            std::string::npos);
  EXPECT_NE(diags.items()[2].message.find("--set nonsense: expected"),
            std::string::npos);
  EXPECT_EQ(diags.items()[0].where.file, "<command line>");
}

TEST(GraphParseTest, MissingFileIsAnError) {
  Diagnostics diags;
  ParseGraphFile("/nonexistent/graph.yaml", &diags);
  ASSERT_EQ(diags.items().size(), 1u);
  EXPECT_EQ(diags.items()[0].where.file, "/nonexistent/graph.yaml");
  EXPECT_NE(diags.items()[0].message.find("cannot open"), std::string::npos);
}

TEST(GraphParseTest, ParseNodeStringDefaultsNameToType) {
  Diagnostics diags;
  NodeConfig n =
      ParseNodeString("type: test/Scale\nparams: {factor: 3}\n", "", &diags);
  ASSERT_TRUE(diags.empty()) << diags.ToString();
  EXPECT_EQ(n.name, "test/Scale");
  EXPECT_EQ(n.params.at("factor").text, "3");
}

TEST(GraphParseTest, DiagnosticsFormatAndOrder) {
  Diagnostics diags;
  diags.Add({"g.yaml", 9, 3}, "late");
  diags.Add({"<command line>", 0, 0}, "cmd");
  diags.Add({"g.yaml", 2, 1}, "early");
  ASSERT_EQ(diags.items().size(), 3u);
  EXPECT_EQ(diags.items()[0].ToString(), "g.yaml:2:1: error: early");
  EXPECT_EQ(diags.items()[1].ToString(), "g.yaml:9:3: error: late");
  EXPECT_EQ(diags.items()[2].ToString(), "<command line>: error: cmd");
  Status s = diags.ToStatus();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("3 errors"), std::string::npos);
  EXPECT_TRUE(Diagnostics().ToStatus().ok());
}

}  // namespace
}  // namespace rir
