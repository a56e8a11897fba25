#pragma once
// Templates of `rir new-plugin`. Placeholders, replaced by the command:
//   @DOMAIN@  plugin domain ("demo")           @NAME@  node class ("Scale")
//   @FILE@    snake_case file stem ("scale")
// Markers ("rir new-plugin: ...") let a later `rir new-plugin DOMAIN/Other`
// add its declaration and registration lines without rewriting the files.
//
// The scaffolded node is a working example, not a stub: an affine map of the
// int64 ticks of core/Ticks to doubles (which core/WriteText can write), so
// that the new plugin runs in a graph and its test checks real output.

namespace rir::cli::templates {

inline constexpr char kDeclMarker[] =
    "// rir new-plugin: declarations above this line";
inline constexpr char kRegisterMarker[] =
    "  // rir new-plugin: registrations above this line";

inline constexpr char kCMakeLists[] = R"tpl(# Plugin "@DOMAIN@" (scaffolded by `rir new-plugin`).
# Every *.cc here except plugin.cc and *_test.cc is a node source; they are
# compiled once into an object library used by the plugin library
# (librir_@DOMAIN@.so) and by every *_test.cc, each its own test executable.
# Adding a node is adding files: no edit of this file is needed.
file(GLOB @DOMAIN@_node_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER @DOMAIN@_node_sources EXCLUDE REGEX "(_test|_bench|/plugin)\\.cc$")
add_library(rir_@DOMAIN@_nodes OBJECT ${@DOMAIN@_node_sources})
target_link_libraries(rir_@DOMAIN@_nodes PRIVATE rir_runtime)

rir_plugin(@DOMAIN@ SOURCES plugin.cc $<TARGET_OBJECTS:rir_@DOMAIN@_nodes>)

file(GLOB @DOMAIN@_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(test_src ${@DOMAIN@_tests})
  get_filename_component(test_name ${test_src} NAME_WE)
  rir_test(plugin_@DOMAIN@_${test_name}
    SOURCES ${test_src} $<TARGET_OBJECTS:rir_@DOMAIN@_nodes>
    DEPS rir_runtime LABELS plugins)
endforeach()
)tpl";

inline constexpr char kNodesHeader[] = R"tpl(#pragma once
// Registration functions of the @DOMAIN@ plugin's node types. Each node class
// lives in its own source file (in an anonymous namespace); plugin.cc calls
// these from the plugin's registration function, and unit tests call them to
// register a node into a registry of their own.

#include "engine/runtime/node_registry.h"
#include "engine/runtime/status.h"

namespace rir::@DOMAIN@ {

// rir new-plugin: declarations above this line

}  // namespace rir::@DOMAIN@
)tpl";

inline constexpr char kDecl[] =
    "Status Register@NAME@(NodeRegistry& registry);  // @DOMAIN@/@NAME@\n";

inline constexpr char kPluginCc[] = R"tpl(// Entry points of librir_@DOMAIN@.so (see engine/runtime/plugin_abi.h).

#include "engine/runtime/plugin_abi.h"
#include "plugins/@DOMAIN@/@DOMAIN@_nodes.h"

RIR_PLUGIN("@DOMAIN@: node types scaffolded by rir new-plugin") {
  // rir new-plugin: registrations above this line
  return rir::Status::Ok();
}
)tpl";

inline constexpr char kRegistration[] =
    "  RIR_RETURN_IF_ERROR(rir::@DOMAIN@::Register@NAME@(registry));\n";

inline constexpr char kNodeCc[] = R"tpl(// @DOMAIN@/@NAME@ — maps int64 ticks to doubles: OUT = factor * IN + offset.
//
// Inputs:  IN  (stream, std.int64): e.g. the TICKS of core/Ticks.
// Outputs: OUT (stream, std.double): factor * IN + offset, same tick.
// Params:  factor (double, default 1, [-1e6, 1e6])  multiplier
//          offset (double, default 0)               added after multiplying
// Counters: "values" mapped.
// Concurrency: parallel (no state between ticks).
//
// Example:
//   - name: scaled
//     type: @DOMAIN@/@NAME@
//     inputs:  {IN: ticks}
//     outputs: {OUT: values}
//     params:  {factor: 0.5, offset: 1}
//
// Scaffolded by `rir new-plugin`: replace the contract and Process with the
// node you want, and keep this comment block in step with the contract.

#include <cstdint>

#include "engine/runtime/node.h"
#include "plugins/@DOMAIN@/@DOMAIN@_nodes.h"

namespace rir::@DOMAIN@ {
namespace {

class @NAME@ : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("@DOMAIN@/@NAME@", "Maps int64 ticks to factor * IN + offset.");
    c.Input(StreamPort<int64_t>("IN", "integer values, e.g. tick indices"));
    c.Output(StreamPort<double>("OUT", "factor * IN + offset"));
    c.params.Double("factor", 1.0, "multiplier").Range(-1e6, 1e6);
    c.params.Double("offset", 0.0, "added after multiplying");
    c.concurrency = Concurrency::kParallel;
    return c;
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const int64_t* in, ctx.Input<int64_t>("IN"));
    const Params& p = ctx.params();
    ctx.AddCounter("values", 1.0);
    return ctx.Emit<double>(
        "OUT", p.GetDouble("factor") * static_cast<double>(*in) +
                   p.GetDouble("offset"));
  }
};

}  // namespace

Status Register@NAME@(NodeRegistry& registry) {
  return registry.Register<@NAME@>();
}

}  // namespace rir::@DOMAIN@
)tpl";

inline constexpr char kNodeTest[] = R"tpl(// Unit test of @DOMAIN@/@NAME@ through NodeRunner (engine/runtime/node_runner.h).

#include <gtest/gtest.h>

#include <cstdint>

#include "engine/runtime/node_runner.h"
#include "plugins/@DOMAIN@/@DOMAIN@_nodes.h"

namespace rir::@DOMAIN@ {
namespace {

// A registry of this test's own, so the test needs no plugin loading.
const NodeRegistry& Registry() {
  static NodeRegistry* registry = [] {
    auto* r = new NodeRegistry();
    Status status = Register@NAME@(*r);
    EXPECT_TRUE(status.ok()) << status;
    return r;
  }();
  return *registry;
}

TEST(@NAME@Test, DefaultParamsAreValid) {
  NodeRunner runner("type: @DOMAIN@/@NAME@", Registry());
  EXPECT_TRUE(runner.status().ok()) << runner.status();
}

TEST(@NAME@Test, MapsEveryTick) {
  NodeRunner runner(R"yaml(
    type: @DOMAIN@/@NAME@
    params: {factor: 0.5, offset: 1}
  )yaml", Registry());
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  for (int64_t tick = 0; tick < 4; ++tick) {
    runner.AddInput("IN", Packet::Make<int64_t>(tick * 10, tick, tick / 30.0));
  }
  ASSERT_TRUE(runner.Run().ok());
  const auto& out = runner.Outputs("OUT");
  ASSERT_EQ(out.size(), 4u);
  for (int64_t tick = 0; tick < 4; ++tick) {
    EXPECT_EQ(out[tick].tick(), tick);
    EXPECT_DOUBLE_EQ(*out[tick].Get<double>().value(), 0.5 * tick * 10 + 1);
  }
  EXPECT_DOUBLE_EQ(runner.counters().at("values"), 4.0);
}

TEST(@NAME@Test, RejectsFactorOutOfRange) {
  NodeRunner runner(R"yaml(
    type: @DOMAIN@/@NAME@
    params: {factor: 1e9}
  )yaml", Registry());
  ASSERT_FALSE(runner.status().ok());
  EXPECT_NE(runner.status().ToString().find("factor"), std::string::npos)
      << runner.status();
}

}  // namespace
}  // namespace rir::@DOMAIN@
)tpl";

inline constexpr char kReadme[] = R"tpl(# Plugin `@DOMAIN@`

Scaffolded by `rir new-plugin`. Library: `librir_@DOMAIN@.so`, built from
this folder by `rir_plugin(@DOMAIN@ ...)` (see `CMakeLists.txt`). How to
write, register and test nodes: `docs/plugins.md`.

## Node types

Generated reference: `rir describe @DOMAIN@/<Name>` (add `--markdown` for
tables), and the JSON Schemas in `schemas/nodes/@DOMAIN@/` (`rir schema`).

- `@DOMAIN@/@NAME@` — maps int64 ticks to `factor * IN + offset` (doubles).

## Example graph

```yaml
graph: @DOMAIN@_example
plugins: [core, @DOMAIN@]
args:
  output: {default: out, doc: "result folder"}
nodes:
  - name: clock
    type: core/Ticks
    outputs: {TICKS: ticks}
    params: {count: 5}
  - name: mapped
    type: @DOMAIN@/@NAME@
    inputs: {IN: ticks}
    outputs: {OUT: values}
    params: {factor: 0.5}
  - name: write
    type: core/WriteText
    inputs: {VALUES: values}
    params: {path: "${output}/values.txt"}
```

## Tests

`ctest -R plugin_@DOMAIN@_` runs every `*_test.cc` of this folder.
)tpl";

}  // namespace rir::cli::templates
