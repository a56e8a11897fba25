// CheckPluginHeader: every field of the plain-C header is compared, and a
// difference is reported with the library, the field and both values.

#include <gtest/gtest.h>

#include <string>

#include "engine/runtime/plugin_loader.h"

namespace rir {
namespace {

constexpr char kLibrary[] = "/opt/rir/plugins/librir_sample.so";

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(HeaderCheckTest, HostHeaderDescribesThisBuild) {
  const RirPluginHeader& host = HostPluginHeader();
  EXPECT_EQ(host.struct_size, sizeof(RirPluginHeader));
  EXPECT_EQ(host.abi_version, RIR_PLUGIN_ABI_VERSION);
  EXPECT_STREQ(host.engine_version, RIR_ENGINE_VERSION);
  EXPECT_STREQ(host.build_type, RIR_BUILD_TYPE);
  EXPECT_STREQ(host.opencv_version, RIR_OPENCV_VERSION);
  EXPECT_TRUE(CheckPluginHeader(host, host, kLibrary).ok());
}

TEST(HeaderCheckTest, StructSizeMismatchIsRefused) {
  RirPluginHeader plugin = HostPluginHeader();
  plugin.struct_size = 8;
  Status status = CheckPluginHeader(plugin, HostPluginHeader(), kLibrary);
  ASSERT_EQ(status.code(), StatusCode::kFailedPrecondition);
  EXPECT_TRUE(Contains(status.ToString(), "struct_size = 8")) << status;
  EXPECT_TRUE(Contains(status.ToString(), kLibrary)) << status;
}

struct StringField {
  const char* name;
  const char* RirPluginHeader::*member;
};

class StringFieldTest : public testing::TestWithParam<StringField> {};

TEST_P(StringFieldTest, MismatchNamesLibraryFieldAndBothValues) {
  const StringField field = GetParam();
  const RirPluginHeader& host = HostPluginHeader();
  RirPluginHeader plugin = host;
  plugin.*field.member = "other-9.9";
  Status status = CheckPluginHeader(plugin, host, kLibrary);
  ASSERT_EQ(status.code(), StatusCode::kFailedPrecondition) << status;
  const std::string message = status.ToString();
  EXPECT_TRUE(Contains(message, kLibrary)) << message;
  EXPECT_TRUE(Contains(message, std::string(field.name) + " = \"other-9.9\""))
      << message;
  EXPECT_TRUE(Contains(
      message, std::string(field.name) + " = \"" + (host.*field.member) + "\""))
      << message;
}

TEST_P(StringFieldTest, NullStringIsAMismatchNotACrash) {
  const StringField field = GetParam();
  RirPluginHeader plugin = HostPluginHeader();
  plugin.*field.member = nullptr;
  Status status = CheckPluginHeader(plugin, HostPluginHeader(), kLibrary);
  ASSERT_EQ(status.code(), StatusCode::kFailedPrecondition) << status;
  EXPECT_TRUE(Contains(status.ToString(), "(null)")) << status;
}

INSTANTIATE_TEST_SUITE_P(
    AllFields, StringFieldTest,
    testing::Values(
        StringField{"engine_version", &RirPluginHeader::engine_version},
        StringField{"compiler", &RirPluginHeader::compiler},
        StringField{"stdlib_abi", &RirPluginHeader::stdlib_abi},
        StringField{"eigen_version", &RirPluginHeader::eigen_version},
        StringField{"opencv_version", &RirPluginHeader::opencv_version},
        StringField{"pcl_version", &RirPluginHeader::pcl_version},
        StringField{"ceres_version", &RirPluginHeader::ceres_version},
        StringField{"octomap_version", &RirPluginHeader::octomap_version},
        StringField{"build_type", &RirPluginHeader::build_type}),
    [](const testing::TestParamInfo<StringField>& info) {
      return std::string(info.param.name);
    });

TEST(HeaderCheckTest, DescriptionIsNotCompared) {
  RirPluginHeader plugin = HostPluginHeader();
  plugin.description = "anything at all";
  EXPECT_TRUE(CheckPluginHeader(plugin, HostPluginHeader(), kLibrary).ok());
}

}  // namespace
}  // namespace rir
