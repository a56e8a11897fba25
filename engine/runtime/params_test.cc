// ParamSpec, ParamDef::Check, ParseParamValue, ParamValueToString, Params.

#include "engine/runtime/params.h"

#include <gtest/gtest.h>

namespace rir {
namespace {

ParamSpec Spec() {
  ParamSpec spec;
  spec.Bool("fixed_height", true, "keep the base height fixed");
  spec.Int("segment_frames", 1000, "frames per SfM segment")
      .Range(1, 1000000)
      .Units("frames");
  spec.Double("factor", 0.5, "multiplier").Min(0.0);
  spec.String("name", "kitchen", "place name");
  spec.Path("input", "", "dataset folder").Required();
  spec.Enum("mode", "planar", {"planar", "free"}, "pose model");
  spec.NumberList("sizes_m", {0.1, 0.2}, "voxel sizes").Range(0.01, 1.0);
  spec.StringList("cameras", {"cam0"}, "cameras to use");
  return spec;
}

const ParamDef& Def(const ParamSpec& spec, const std::string& name) {
  const ParamDef* def = spec.Find(name);
  EXPECT_NE(def, nullptr) << name;
  return *def;
}

std::string Error(const ParamSpec& spec, const std::string& name,
                  const std::string& text) {
  StatusOr<ParamValue> v = ParseParamValue(Def(spec, name), text);
  return v.ok() ? "OK: " + ParamValueToString(*v) : v.status().message();
}

TEST(ParamSpecTest, BuildersRecordEverything) {
  const ParamSpec spec = Spec();
  ASSERT_EQ(spec.defs().size(), 8u);
  const ParamDef& frames = Def(spec, "segment_frames");
  EXPECT_EQ(frames.type, ParamType::kInt);
  EXPECT_EQ(std::get<int64_t>(frames.default_value), 1000);
  EXPECT_EQ(frames.units, "frames");
  EXPECT_EQ(frames.doc, "frames per SfM segment");
  EXPECT_EQ(*frames.min, 1.0);
  EXPECT_EQ(*frames.max, 1000000.0);
  EXPECT_TRUE(Def(spec, "input").required);
  EXPECT_FALSE(Def(spec, "factor").max.has_value());
  EXPECT_EQ(Def(spec, "mode").choices,
            (std::vector<std::string>{"planar", "free"}));
  EXPECT_EQ(spec.Find("nope"), nullptr);
  EXPECT_STREQ(ParamTypeName(ParamType::kNumberList), "number list");
}

TEST(ParamSpecTest, DefaultsAreValid) {
  const ParamSpec spec = Spec();
  for (const ParamDef& d : spec.defs()) {
    if (d.required) continue;
    EXPECT_TRUE(d.Check(d.default_value).ok()) << d.name;
  }
}

TEST(ParamCheckTest, MessagesReadLikeCeres) {
  const ParamSpec spec = Spec();
  EXPECT_EQ(Def(spec, "factor").Check(ParamValue(-3.0)).message(),
            "factor = -3 violates factor >= 0");
  EXPECT_EQ(Def(spec, "segment_frames").Check(ParamValue(int64_t{0})).message(),
            "segment_frames = 0 violates segment_frames >= 1");
  EXPECT_EQ(
      Def(spec, "segment_frames").Check(ParamValue(int64_t{2000000})).message(),
      "segment_frames = 2000000 violates segment_frames <= 1000000");
  EXPECT_EQ(Def(spec, "mode").Check(ParamValue(std::string("fre"))).message(),
            "mode = fre violates mode in {planar, free}");
  EXPECT_EQ(Def(spec, "sizes_m")
                .Check(ParamValue(std::vector<double>{0.1, 2.0}))
                .message(),
            "sizes_m[1] = 2 violates sizes_m[i] <= 1");
  EXPECT_EQ(Def(spec, "factor").Check(ParamValue(std::string("x"))).code(),
            StatusCode::kInvalidArgument);
  // An int is a valid double.
  EXPECT_TRUE(Def(spec, "factor").Check(ParamValue(int64_t{2})).ok());
}

TEST(ParseParamValueTest, Bools) {
  const ParamSpec spec = Spec();
  EXPECT_EQ(Error(spec, "fixed_height", "true"), "OK: true");
  EXPECT_EQ(Error(spec, "fixed_height", " False "), "OK: false");
  EXPECT_EQ(Error(spec, "fixed_height", "yes"),
            "fixed_height = yes is not a bool (write true or false)");
  EXPECT_EQ(Error(spec, "fixed_height", "1"),
            "fixed_height = 1 is not a bool (write true or false)");
}

TEST(ParseParamValueTest, IntsRejectFractionsAndCheckRange) {
  const ParamSpec spec = Spec();
  EXPECT_EQ(Error(spec, "segment_frames", "250"), "OK: 250");
  EXPECT_EQ(Error(spec, "segment_frames", "1.5"),
            "segment_frames = 1.5 is not an integer");
  EXPECT_EQ(Error(spec, "segment_frames", ""),
            "segment_frames = '' is not an integer");
  EXPECT_EQ(Error(spec, "segment_frames", "-3"),
            "segment_frames = -3 violates segment_frames >= 1");
  EXPECT_EQ(Error(spec, "segment_frames", "99999999999999999999"),
            "segment_frames = 99999999999999999999 does not fit in a 64-bit "
            "integer");
}

TEST(ParseParamValueTest, DoublesAcceptInts) {
  const ParamSpec spec = Spec();
  EXPECT_EQ(Error(spec, "factor", "3"), "OK: 3");
  EXPECT_EQ(Error(spec, "factor", "0.3"), "OK: 0.3");
  EXPECT_EQ(Error(spec, "factor", "1e-6"), "OK: 1e-06");
  EXPECT_EQ(Error(spec, "factor", "abc"), "factor = abc is not a number");
  EXPECT_EQ(Error(spec, "factor", "nan"), "factor = nan is not a number");
  EXPECT_EQ(Error(spec, "factor", "-0.1"),
            "factor = -0.1 violates factor >= 0");
}

TEST(ParseParamValueTest, StringsPathsAndEnums) {
  const ParamSpec spec = Spec();
  EXPECT_EQ(Error(spec, "name", "office 2"), "OK: \"office 2\"");
  EXPECT_EQ(Error(spec, "name", "\"quoted\""), "OK: quoted");
  EXPECT_EQ(Error(spec, "input", "data/kitchen"), "OK: data/kitchen");
  EXPECT_EQ(Error(spec, "mode", "free"), "OK: free");
  EXPECT_EQ(Error(spec, "mode", "Free"),
            "mode = Free violates mode in {planar, free}");
}

TEST(ParseParamValueTest, Lists) {
  const ParamSpec spec = Spec();
  EXPECT_EQ(Error(spec, "sizes_m", "[0.05, 0.5]"), "OK: [0.05, 0.5]");
  EXPECT_EQ(Error(spec, "sizes_m", "0.05"), "OK: [0.05]");
  EXPECT_EQ(Error(spec, "sizes_m", "[]"), "OK: []");
  EXPECT_EQ(Error(spec, "sizes_m", "[0.1, x]"),
            "sizes_m[1] = x is not a number");
  EXPECT_EQ(Error(spec, "sizes_m", "[0.1, 3]"),
            "sizes_m[1] = 3 violates sizes_m[i] <= 1");
  EXPECT_NE(Error(spec, "sizes_m", "[0.1").find("is not a list"),
            std::string::npos);
  EXPECT_NE(Error(spec, "sizes_m", "{a: 1}").find("is not a list"),
            std::string::npos);
  EXPECT_EQ(Error(spec, "cameras", "[cam0, \"cam 1\"]"),
            "OK: [cam0, \"cam 1\"]");
  EXPECT_EQ(Error(spec, "cameras", "cam2"), "OK: [cam2]");
}

TEST(ParamValueToStringTest, ReadsBackTheSameValue) {
  const ParamSpec spec = Spec();
  for (const ParamDef& d : spec.defs()) {
    const std::string text = ParamValueToString(d.default_value);
    StatusOr<ParamValue> back = ParseParamValue(d, text);
    if (d.required) continue;
    ASSERT_TRUE(back.ok()) << d.name << " " << text << ": " << back.status();
    EXPECT_EQ(*back, d.default_value) << d.name << " " << text;
  }
  EXPECT_EQ(ParamValueToString(ParamValue(std::string("true"))), "\"true\"");
  EXPECT_EQ(ParamValueToString(ParamValue(std::string("12"))), "\"12\"");
  EXPECT_EQ(ParamValueToString(ParamValue(std::string(""))), "\"\"");
  EXPECT_EQ(ParamValueToString(ParamValue(0.1 + 0.2)), "0.30000000000000004");
}

TEST(ParamsTest, DefaultsSetAndGet) {
  Params p = Params::Defaults(Spec());
  EXPECT_TRUE(p.Has("factor"));
  EXPECT_FALSE(p.Has("nope"));
  EXPECT_EQ(p.values().size(), 8u);
  EXPECT_TRUE(p.GetBool("fixed_height"));
  EXPECT_EQ(p.GetInt("segment_frames"), 1000);
  EXPECT_DOUBLE_EQ(p.GetDouble("factor"), 0.5);
  EXPECT_EQ(p.GetString("mode"), "planar");
  EXPECT_EQ(p.GetNumbers("sizes_m"), (std::vector<double>{0.1, 0.2}));
  EXPECT_EQ(p.GetStrings("cameras"), std::vector<std::string>{"cam0"});
  p.Set("factor", int64_t{4});
  EXPECT_DOUBLE_EQ(p.GetDouble("factor"), 4.0);
}

TEST(ParamsDeathTest, GettersAbortOnNodeBugs) {
  const Params p = Params::Defaults(Spec());
  EXPECT_DEATH(p.GetInt("segment_frame"),
               "GetInt\\(\"segment_frame\"\\): no such parameter");
  EXPECT_DEATH(p.GetInt("factor"),
               "GetInt\\(\"factor\"\\): the parameter holds a double");
}

}  // namespace
}  // namespace rir
