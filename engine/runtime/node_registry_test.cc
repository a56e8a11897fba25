// NodeContract checks and roles, NodeRegistry registration and lookup.

#include "engine/runtime/node_registry.h"

#include <gtest/gtest.h>

#include "engine/runtime/closest_name.h"
#include "engine/runtime/graph_test_nodes.h"

namespace rir {
namespace {

using testing::Numbers;
using testing::Scale;

TEST(NodeContractTest, Roles) {
  EXPECT_EQ(testing::Numbers::Contract().Role(), NodeRole::kSource);
  EXPECT_EQ(testing::Scale::Contract().Role(), NodeRole::kStream);
  EXPECT_EQ(testing::Sum::Contract().Role(), NodeRole::kCollector);
  EXPECT_EQ(testing::Negate::Contract().Role(), NodeRole::kSide);
  EXPECT_STREQ(NodeRoleName(NodeRole::kCollector), "collector");
}

TEST(NodeContractTest, FindPortsAndAnyPorts) {
  const NodeContract c = Scale::Contract();
  ASSERT_NE(c.FindInput("OFFSET"), nullptr);
  EXPECT_EQ(c.FindInput("OFFSET")->kind, PortKind::kSide);
  EXPECT_TRUE(c.FindInput("OFFSET")->optional);
  EXPECT_EQ(c.FindInput("OUT"), nullptr);
  EXPECT_EQ(c.FindOutput("OUT")->type_key, "std.double");
  EXPECT_EQ(AnyStreamPort("X", "").type_key, "*");
  EXPECT_EQ(AnySidePort("X", "").kind, PortKind::kSide);
}

TEST(NodeContractTest, CheckRejectsBrokenContracts) {
  NodeContract dup("t/Dup", "");
  dup.Input(StreamPort<double>("IN", "")).Input(StreamPort<double>("IN", ""));
  EXPECT_NE(dup.Check().ToString().find("input port IN is declared twice"),
            std::string::npos);

  NodeContract side_collect("t/SideCollect", "");
  side_collect.Input(SidePort<double>("RIG", "").Collect());
  EXPECT_NE(side_collect.Check().ToString().find("only stream inputs"),
            std::string::npos);

  NodeContract collector("t/Collector", "");
  collector.Input(StreamPort<double>("IN", "").Collect());
  collector.Output(StreamPort<double>("OUT", ""));
  EXPECT_NE(collector.Check().ToString().find("collector has stream output"),
            std::string::npos);

  NodeContract source("t/Source", "");
  source.Output(StreamPort<double>("OUT", ""));
  source.concurrency = Concurrency::kParallel;
  EXPECT_NE(source.Check().ToString().find("a source must be serial"),
            std::string::npos);

  NodeContract bad_default("t/BadDefault", "");
  bad_default.params.Int("n", -1, "count").Min(0);
  EXPECT_EQ(bad_default.Check().ToString(),
            "node contract t/BadDefault: default of parameter n is invalid: "
            "n = -1 violates n >= 0");

  EXPECT_TRUE(Scale::Contract().Check().ok());
}

TEST(NodeRegistryTest, RegisterFindCreate) {
  NodeRegistry registry;
  ASSERT_TRUE(registry.Register<Scale>().ok());
  const NodeTypeEntry* entry = registry.Find("test/Scale");
  ASSERT_NE(entry, nullptr);
  EXPECT_EQ(entry->library, "");
  EXPECT_EQ(entry->contract.doc, "Scales numbers.");
  StatusOr<std::unique_ptr<Node>> node = registry.Create("test/Scale");
  ASSERT_TRUE(node.ok()) << node.status();
  EXPECT_NE(node->get(), nullptr);
  StatusOr<std::unique_ptr<Node>> missing = registry.Create("test/Scal");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("did you mean test/Scale?"),
            std::string::npos);
}

TEST(NodeRegistryTest, DuplicateNamesBothLibraries) {
  NodeRegistry registry;
  registry.SetCurrentLibrary("/plugins/librir_a.so");
  ASSERT_TRUE(registry.Register<Scale>().ok());
  registry.SetCurrentLibrary("/plugins/librir_b.so");
  Status s = registry.Register<Scale>();
  EXPECT_EQ(s.code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(s.message(),
            "node type test/Scale is already registered by "
            "/plugins/librir_a.so; cannot register it again from "
            "/plugins/librir_b.so");
  EXPECT_EQ(registry.Find("test/Scale")->library, "/plugins/librir_a.so");
}

TEST(NodeRegistryTest, RejectsUnregisteredTypeKeysAndBadContracts) {
  NodeRegistry registry;
  NodeContract c("t/Odd", "");
  c.Input(PortSpec{"IN", PortKind::kStream, "nobody.Registered", ""});
  Status s = registry.Register(c, [] { return std::make_unique<Scale>(); });
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("payload type nobody.Registered, which is not "
                             "registered"),
            std::string::npos);
  NodeContract any("t/Any", "");
  any.Input(AnyStreamPort("IN", ""));
  EXPECT_TRUE(
      registry.Register(any, [] { return std::make_unique<Scale>(); }).ok());
  NodeContract broken("t/Broken", "");
  broken.Output(StreamPort<double>("OUT", ""))
      .Output(StreamPort<double>("OUT", ""));
  EXPECT_EQ(registry.Register(broken, [] { return std::make_unique<Scale>(); })
                .code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(registry.Find("t/Broken"), nullptr);
}

TEST(NodeRegistryTest, TypeNamesSortedAndClosestName) {
  NodeRegistry registry;
  testing::RegisterTestNodes(&registry);
  EXPECT_EQ(
      registry.TypeNames(),
      (std::vector<std::string>{"test/Negate", "test/Numbers", "test/Scale",
                                "test/Sum", "test/Upper", "test/Write"}));
  EXPECT_EQ(registry.ClosestName("test/scale"), "test/Scale");
  EXPECT_EQ(registry.ClosestName("test/Sums"), "test/Sum");
  EXPECT_EQ(registry.ClosestName("Numbers"), "");  // too far: no guess
  EXPECT_EQ(registry.ClosestName("sfm/PanoramicSfm"), "");
  EXPECT_EQ(NodeRegistry().ClosestName("test/Scale"), "");
}

TEST(ClosestNameTest, EditDistance) {
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3);
  EXPECT_EQ(EditDistance("", "abc"), 3);
  EXPECT_EQ(EditDistance("abc", "abc"), 0);
  EXPECT_EQ(ClosestName("factr", {"mode", "factor"}), "factor");
  EXPECT_EQ(JoinNames({}), "none");
  EXPECT_EQ(JoinNames({"a", "b"}), "a, b");
}

TEST(NodeRegistryTest, GlobalIsOneInstance) {
  EXPECT_EQ(&NodeRegistry::Global(), &NodeRegistry::Global());
  EXPECT_EQ(&NodeRegistry::Global().types(), &TypeRegistry::Global());
}

}  // namespace
}  // namespace rir
