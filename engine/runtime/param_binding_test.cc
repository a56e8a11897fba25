// ParamBinding (params bound to options-struct fields) and typed ports, on a
// node run by NodeRunner as in a graph.

#include "engine/runtime/param_binding.h"

#include <gtest/gtest.h>

#include "engine/runtime/node.h"
#include "engine/runtime/node_registry.h"
#include "engine/runtime/node_runner.h"

namespace rir {
namespace {

enum class Model { kPlanar, kFree };

struct CheckOptions {
  bool enabled = true;
  double min_agree_fraction = 0.5;
};
struct Inner {
  CheckOptions check;
};
struct TestOptions {
  bool planar = true;
  int segment_frames = 1000;
  size_t cache_mb = 1024;
  int64_t big = -5;
  float gain = 0.25f;
  std::string loss = "huber";
  std::string debug_dir;
  std::vector<double> sizes_m = {0.1, 0.2};
  std::vector<std::string> cameras = {"cam0"};
  Model model = Model::kFree;
  CheckOptions depth_check;
  Inner inner;
};

const ParamBinding<TestOptions>& TestParams() {
  static const ParamBinding<TestOptions> b = [] {
    ParamBinding<TestOptions> b;
    b.Bind("planar", &TestOptions::planar, "planar base");
    b.Bind("segment_frames", &TestOptions::segment_frames, "frames")
        .Range(2, 1e9)
        .Units("frames");
    b.Bind("cache_mb", &TestOptions::cache_mb, "cache").Units("MiB");
    b.Bind("big", &TestOptions::big, "a 64-bit int");
    b.Bind("gain", &TestOptions::gain, "a float").Range(0, 1);
    b.Bind("loss", &TestOptions::loss, "robust loss")
        .Choices({"huber", "cauchy", "none"});
    b.Bind("debug_dir", &TestOptions::debug_dir, "debug folder");
    b.Bind("sizes_m", &TestOptions::sizes_m, "sizes").Min(0.01);
    b.Bind("cameras", &TestOptions::cameras, "cameras");
    b.BindEnum("model", &TestOptions::model,
               {{"planar", Model::kPlanar}, {"free", Model::kFree}},
               "pose model");
    b.Bind("depth_check",
           Field(&TestOptions::depth_check, &CheckOptions::enabled),
           "dense check");
    b.Bind("depth_check_min_agree_fraction",
           Field(&TestOptions::depth_check, &CheckOptions::min_agree_fraction),
           "agreement")
        .Range(0, 1);
    b.Bind("inner_check_min_agree_fraction",
           Field(&TestOptions::inner, &Inner::check,
                 &CheckOptions::min_agree_fraction),
           "three levels deep")
        .Range(0, 1);
    return b;
  }();
  return b;
}

const ParamDef& Def(const std::string& name) {
  const ParamDef* d = TestParams().spec().Find(name);
  EXPECT_NE(d, nullptr) << name;
  return *d;
}

TEST(ParamBindingTest, DefaultsAreTheFieldsInitialValues) {
  EXPECT_EQ(Def("planar").type, ParamType::kBool);
  EXPECT_EQ(Def("planar").default_value, ParamValue(true));
  EXPECT_EQ(Def("segment_frames").type, ParamType::kInt);
  EXPECT_EQ(Def("segment_frames").default_value, ParamValue(int64_t{1000}));
  EXPECT_EQ(Def("segment_frames").units, "frames");
  EXPECT_EQ(Def("cache_mb").default_value, ParamValue(int64_t{1024}));
  EXPECT_EQ(Def("big").default_value, ParamValue(int64_t{-5}));
  EXPECT_EQ(Def("gain").type, ParamType::kDouble);
  EXPECT_EQ(Def("gain").default_value, ParamValue(0.25));
  EXPECT_EQ(Def("loss").type, ParamType::kEnum);
  EXPECT_EQ(Def("loss").default_value, ParamValue(std::string("huber")));
  EXPECT_EQ(Def("debug_dir").type, ParamType::kString);
  EXPECT_EQ(Def("sizes_m").type, ParamType::kNumberList);
  EXPECT_EQ(Def("sizes_m").default_value,
            ParamValue(std::vector<double>{0.1, 0.2}));
  EXPECT_EQ(Def("cameras").type, ParamType::kStringList);
  EXPECT_EQ(Def("model").type, ParamType::kEnum);
  EXPECT_EQ(Def("model").choices, (std::vector<std::string>{"planar", "free"}));
  EXPECT_EQ(Def("model").default_value, ParamValue(std::string("free")));
  // Nested fields, two and three levels deep.
  EXPECT_EQ(Def("depth_check").default_value, ParamValue(true));
  EXPECT_EQ(Def("depth_check_min_agree_fraction").default_value,
            ParamValue(0.5));
  EXPECT_EQ(Def("inner_check_min_agree_fraction").default_value,
            ParamValue(0.5));
}

TEST(ParamBindingTest, IntegerFieldsGetTheirTypesLimitsAsRange) {
  // An int field without a Range: the values an int holds; size_t: >= 0; an
  // int64_t field needs no range.
  EXPECT_EQ(*Def("segment_frames").min, 2.0);  // the declared Range
  EXPECT_EQ(*Def("cache_mb").min, 0.0);
  EXPECT_FALSE(Def("cache_mb").max.has_value());
  EXPECT_FALSE(Def("big").min.has_value());
  EXPECT_FALSE(Def("big").max.has_value());
  ParamBinding<TestOptions> b;
  b.Bind("segment_frames", &TestOptions::segment_frames, "frames");
  EXPECT_EQ(*b.spec().defs()[0].min, -2147483648.0);
  EXPECT_EQ(*b.spec().defs()[0].max, 2147483647.0);
  EXPECT_EQ(b.spec().defs()[0].Check(ParamValue(int64_t{3000000000})).message(),
            "segment_frames = 3000000000 violates segment_frames <= "
            "2147483647");
}

TEST(ParamBindingTest, ApplyFillsTheStructFromResolvedParams) {
  Params p = Params::Defaults(TestParams().spec());
  TestOptions o = TestParams().Apply(p);
  EXPECT_TRUE(o.planar);
  EXPECT_EQ(o.segment_frames, 1000);
  EXPECT_EQ(o.model, Model::kFree);
  p.Set("planar", false);
  p.Set("segment_frames", int64_t{250});
  p.Set("cache_mb", int64_t{3});
  p.Set("big", int64_t{1} << 40);
  p.Set("gain", int64_t{1});  // YAML writes 1 for 1.0
  p.Set("loss", std::string("cauchy"));
  p.Set("debug_dir", std::string("/tmp/x"));
  p.Set("sizes_m", std::vector<double>{0.5});
  p.Set("cameras", std::vector<std::string>{"a", "b"});
  p.Set("model", std::string("planar"));
  p.Set("depth_check", false);
  p.Set("depth_check_min_agree_fraction", 0.75);
  p.Set("inner_check_min_agree_fraction", 0.125);
  o = TestParams().Apply(p);
  EXPECT_FALSE(o.planar);
  EXPECT_EQ(o.segment_frames, 250);
  EXPECT_EQ(o.cache_mb, 3u);
  EXPECT_EQ(o.big, int64_t{1} << 40);
  EXPECT_EQ(o.gain, 1.0f);
  EXPECT_EQ(o.loss, "cauchy");
  EXPECT_EQ(o.debug_dir, "/tmp/x");
  EXPECT_EQ(o.sizes_m, std::vector<double>{0.5});
  EXPECT_EQ(o.cameras, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(o.model, Model::kPlanar);
  EXPECT_FALSE(o.depth_check.enabled);
  EXPECT_EQ(o.depth_check.min_agree_fraction, 0.75);
  EXPECT_EQ(o.inner.check.min_agree_fraction, 0.125);
  // Fields the binding does not name keep their defaults.
  EXPECT_EQ(o.inner.check.enabled, true);
}

TEST(ParamBindingTest, RangeAndChoicesCheckValues) {
  EXPECT_EQ(Def("segment_frames").Check(ParamValue(int64_t{1})).message(),
            "segment_frames = 1 violates segment_frames >= 2");
  EXPECT_EQ(
      Def("depth_check_min_agree_fraction").Check(ParamValue(1.5)).message(),
      "depth_check_min_agree_fraction = 1.5 violates "
      "depth_check_min_agree_fraction <= 1");
  EXPECT_EQ(Def("cache_mb").Check(ParamValue(int64_t{-1})).message(),
            "cache_mb = -1 violates cache_mb >= 0");
  EXPECT_EQ(Def("loss").Check(ParamValue(std::string("l2"))).message(),
            "loss = l2 violates loss in {huber, cauchy, none}");
  EXPECT_EQ(Def("model").Check(ParamValue(std::string("6dof"))).message(),
            "model = 6dof violates model in {planar, free}");
  // A value of the wrong type is refused before Apply sees it.
  EXPECT_EQ(Def("segment_frames").Check(ParamValue(std::string("x"))).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(Def("planar").Check(ParamValue(1.0)).code(),
            StatusCode::kInvalidArgument);
}

TEST(ParamBindingTest, ContractCheckCatchesADefaultOutsideItsRange) {
  struct Bad {
    int frames = 0;  // outside the declared Range below
  };
  ParamBinding<Bad> b;
  b.Bind("frames", &Bad::frames, "frames").Range(1, 10);
  NodeContract c("test/Bad", "bad default");
  c.Output(SidePort<int64_t>("OUT", "out"));
  b.AddTo(&c.params);
  const Status s = c.Check();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("default of parameter frames is invalid: frames "
                             "= 0 violates frames >= 1"),
            std::string::npos)
      << s;
}

TEST(ParamBindingDeathTest, BindingBugsAbortWhenTheContractIsBuilt) {
  // A range an int field cannot hold: caught as the contract is built.
  EXPECT_DEATH(
      {
        ParamBinding<TestOptions> b;
        b.Bind("segment_frames", &TestOptions::segment_frames, "f")
            .Range(0, 1e12);
      },
      "binding of param segment_frames: the range bound 1000000000000 does "
      "not fit");
  EXPECT_DEATH(
      {
        ParamBinding<TestOptions> b;
        b.Bind("planar", &TestOptions::planar, "p").Choices({"a"});
      },
      "binding of param planar: Choices on a field that is not a "
      "std::string");
  // Params of another contract (a value of the wrong type, or a missing
  // name) are a bug of the node.
  Params wrong = Params::Defaults(TestParams().spec());
  wrong.Set("segment_frames", 2.5);
  EXPECT_DEATH(TestParams().Apply(wrong),
               "binding of param segment_frames: the value 2.5 does not fit");
  EXPECT_DEATH(TestParams().Apply(Params()),
               "binding of param planar: not in the params");
}

// A node declared the new way: typed ports and bound params.
struct ScaleOptions {
  double factor = 2.0;
  int64_t offset = 0;
};
const ParamBinding<ScaleOptions>& ScaleParams() {
  static const ParamBinding<ScaleOptions> b = [] {
    ParamBinding<ScaleOptions> b;
    b.Bind("factor", &ScaleOptions::factor, "multiplier").Min(0);
    b.Bind("offset", &ScaleOptions::offset, "added");
    return b;
  }();
  return b;
}

class TypedScale : public Node {
 public:
  static constexpr StreamIn<int64_t> kIn{"IN", "numbers"};
  static constexpr SideIn<double> kBias{"BIAS", "added", kOptionalPort};
  static constexpr StreamOut<double> kOut{"OUT", "scaled numbers"};
  static NodeContract Contract() {
    NodeContract c("test/TypedScale", "Multiplies a number.");
    c.Input(kIn).Input(kBias).Output(kOut);
    ScaleParams().AddTo(&c.params);
    return c;
  }
  Status Process(NodeContext& ctx) override {
    const ScaleOptions o = ScaleParams().Apply(ctx.params());
    RIR_ASSIGN_OR_RETURN(const int64_t* x, ctx.Input(kIn));
    RIR_ASSIGN_OR_RETURN(const double* bias, ctx.Input(kBias));
    return ctx.Emit(kOut, *x * o.factor + o.offset + (bias ? *bias : 0.0));
  }
};

class TypedSum : public Node {
 public:
  static constexpr CollectIn<double> kIn{"IN", "numbers"};
  static constexpr SideOut<double> kSum{"SUM", "their sum"};
  static NodeContract Contract() {
    NodeContract c("test/TypedSum", "Sums a stream.");
    c.Input(kIn).Output(kSum);
    return c;
  }
  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(std::vector<const double*> xs, ctx.Input(kIn));
    double sum = 0;
    for (const double* x : xs) sum += *x;
    return ctx.Emit(kSum, sum);
  }
};

const NodeRegistry& Registry() {
  static const NodeRegistry* r = [] {
    auto* r = new NodeRegistry;
    EXPECT_TRUE(r->Register<TypedScale>().ok());
    EXPECT_TRUE(r->Register<TypedSum>().ok());
    return r;
  }();
  return *r;
}

TEST(TypedPortsTest, SpecsCarryTypeKindAndFlags) {
  const NodeContract c = TypedScale::Contract();
  ASSERT_EQ(c.inputs.size(), 2u);
  EXPECT_EQ(c.inputs[0].name, "IN");
  EXPECT_EQ(c.inputs[0].type_key, TypeKey<int64_t>());
  EXPECT_EQ(c.inputs[0].kind, PortKind::kStream);
  EXPECT_FALSE(c.inputs[0].optional);
  EXPECT_EQ(c.inputs[1].kind, PortKind::kSide);
  EXPECT_TRUE(c.inputs[1].optional);
  EXPECT_EQ(c.outputs[0].type_key, TypeKey<double>());
  EXPECT_TRUE(TypedSum::Contract().inputs[0].collect);
  EXPECT_EQ(TypedSum::Contract().Role(), NodeRole::kCollector);
  EXPECT_EQ(StreamIn<AnyPayload>("X", "any").Spec().type_key, "*");
}

TEST(TypedPortsTest, NodeReadsAndEmitsThroughTheConstants) {
  NodeRunner runner("type: test/TypedScale\nparams: {factor: 3, offset: 1}\n",
                    Registry());
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  runner.AddInput("IN", Packet::Make<int64_t>(2, 0));
  runner.AddInput("IN", Packet::Make<int64_t>(5, 1));
  ASSERT_TRUE(runner.Run().ok());
  ASSERT_EQ(runner.Outputs("OUT").size(), 2u);
  EXPECT_EQ(*runner.Outputs("OUT")[0].Get<double>().value(), 7.0);
  EXPECT_EQ(*runner.Outputs("OUT")[1].Get<double>().value(), 16.0);

  NodeRunner with_bias("type: test/TypedScale\n", Registry());
  with_bias.AddInput("IN", Packet::Make<int64_t>(2, 0));
  with_bias.SetSide("BIAS", Packet::Make<double>(0.5));
  ASSERT_TRUE(with_bias.Run().ok());
  EXPECT_EQ(*with_bias.Outputs("OUT")[0].Get<double>().value(), 4.5);

  // A param outside the bound field's range is the user's error, with the
  // rule.
  NodeRunner bad("type: test/TypedScale\nparams: {factor: -1}\n", Registry());
  EXPECT_NE(bad.status().message().find("factor = -1 violates factor >= 0"),
            std::string::npos)
      << bad.status();
}

TEST(TypedPortsTest, CollectInputGivesEveryValueInTickOrder) {
  NodeRunner runner("type: test/TypedSum\n", Registry());
  for (int64_t t : {2, 0, 1}) {
    runner.AddInput("IN", Packet::Make<double>(t + 0.5, t));
  }
  ASSERT_TRUE(runner.Run().ok());
  EXPECT_EQ(*runner.Outputs("SUM")[0].Get<double>().value(), 4.5);

  // A packet of another type on the port: an error naming the port.
  NodeRunner wrong("type: test/TypedSum\n", Registry());
  wrong.AddInput("IN", Packet::Make<int64_t>(1, 0));
  const Status s = wrong.Run();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.ToString().find("input port IN: expected std.double"),
            std::string::npos)
      << s;
}

}  // namespace
}  // namespace rir
