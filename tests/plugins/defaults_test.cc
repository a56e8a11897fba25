// Every node type's defaults are valid: loads every product plugin in the
// build's plugin folder and checks, for every registered node type, that its
// contract passes Check() and that the default value of every parameter that
// is not marked required passes ParamDef::Check. This is the registry-wide
// version of Ceres' "default options are valid" test.

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/filesystem.hpp>
#include <string>
#include <vector>

#include "engine/runtime/node_registry.h"
#include "engine/runtime/plugin_loader.h"

namespace rir {
namespace {

namespace fs = boost::filesystem;

// librir_*.so files of the build's plugin folder, sorted.
std::vector<std::string> ProductPluginPaths() {
  std::vector<std::string> paths;
  boost::system::error_code ec;
  const fs::path folder(RIR_PLUGIN_BUILD_DIR);
  if (!fs::is_directory(folder, ec)) return paths;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string file = it->path().filename().string();
    if (file.rfind("librir_", 0) == 0 && it->path().extension() == ".so") {
      paths.push_back(it->path().string());
    }
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

class DefaultsTest : public testing::Test {
 protected:
  void SetUp() override {
    paths_ = ProductPluginPaths();
    if (paths_.empty()) {
      GTEST_SKIP() << "no product plugins in " << RIR_PLUGIN_BUILD_DIR
                   << " (engine-only build?)";
    }
    for (const std::string& path : paths_) {
      StatusOr<const PluginInfo*> info =
          PluginLoader::Global().Load(path, registry_);
      ASSERT_TRUE(info.ok()) << info.status();
      EXPECT_FALSE((*info)->node_types.empty())
          << path << " registers no node types";
    }
  }

  std::vector<std::string> paths_;
  NodeRegistry registry_;
};

TEST_F(DefaultsTest, EveryContractPassesItsChecks) {
  for (const std::string& type : registry_.TypeNames()) {
    const NodeTypeEntry* entry = registry_.Find(type);
    ASSERT_NE(entry, nullptr) << type;
    EXPECT_EQ(entry->contract.type, type);
    EXPECT_FALSE(entry->contract.doc.empty()) << type << ": no doc line";
    Status check = entry->contract.Check();
    EXPECT_TRUE(check.ok()) << type << " (" << entry->library << "): " << check;
    EXPECT_FALSE(entry->library.empty()) << type << ": library not recorded";
  }
}

TEST_F(DefaultsTest, EveryDefaultParameterValueIsValid) {
  int checked = 0;
  for (const std::string& type : registry_.TypeNames()) {
    const NodeTypeEntry* entry = registry_.Find(type);
    ASSERT_NE(entry, nullptr) << type;
    for (const ParamDef& def : entry->contract.params.defs()) {
      EXPECT_FALSE(def.doc.empty()) << type << "." << def.name << ": no doc";
      if (def.required) continue;
      Status check = def.Check(def.default_value);
      EXPECT_TRUE(check.ok())
          << type << "." << def.name << " default "
          << ParamValueToString(def.default_value) << ": " << check;
      ++checked;
    }
  }
  RecordProperty("checked_params", checked);
}

TEST_F(DefaultsTest, EveryTypeCanBeCreated) {
  for (const std::string& type : registry_.TypeNames()) {
    StatusOr<std::unique_ptr<Node>> node = registry_.Create(type);
    ASSERT_TRUE(node.ok()) << type << ": " << node.status();
    EXPECT_NE(node->get(), nullptr) << type;
  }
}

}  // namespace
}  // namespace rir
