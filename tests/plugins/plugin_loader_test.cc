// Loading the fixture libraries: one clean load, and one test per way a
// library can be refused, each asserting its specific error. Every test uses
// its own NodeRegistry, so loads do not interfere.

#include "engine/runtime/plugin_loader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/filesystem.hpp>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>

namespace rir {
namespace {

namespace fs = boost::filesystem;

std::string FixturePath(const std::string& name) {
  return std::string(RIR_FIXTURE_PLUGIN_DIR) + "/librir_fixture_" + name +
         ".so";
}

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

// Sets RIR_PLUGIN_PATH for the scope of one test and restores it after.
class ScopedPluginPath {
 public:
  explicit ScopedPluginPath(const std::string& value) {
    if (const char* old = std::getenv("RIR_PLUGIN_PATH")) old_ = old;
    setenv("RIR_PLUGIN_PATH", value.c_str(), 1);
  }
  ~ScopedPluginPath() {
    if (old_) {
      setenv("RIR_PLUGIN_PATH", old_->c_str(), 1);
    } else {
      unsetenv("RIR_PLUGIN_PATH");
    }
  }

 private:
  std::optional<std::string> old_;
};

TEST(PluginLoaderTest, GoodFixtureLoadsAndRegistersItsTypes) {
  NodeRegistry registry;
  const std::string path = FixturePath("good");
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load(path, registry);
  ASSERT_TRUE(info.ok()) << info.status();
  const PluginInfo& plugin = **info;
  EXPECT_EQ(plugin.name, "fixture_good");
  EXPECT_EQ(plugin.path, fs::canonical(path).string());
  EXPECT_EQ(plugin.abi_version, RIR_PLUGIN_ABI_VERSION);
  EXPECT_EQ(plugin.engine_version, HostPluginHeader().engine_version);
  EXPECT_EQ(plugin.build_type, HostPluginHeader().build_type);
  EXPECT_EQ(plugin.description, "fixture_good: a well-formed test plugin");
  EXPECT_EQ(plugin.node_types,
            (std::vector<std::string>{"fixture/Counter", "fixture/Twice"}));

  const NodeTypeEntry* entry = registry.Find("fixture/Twice");
  ASSERT_NE(entry, nullptr);
  EXPECT_EQ(entry->library, plugin.path);
  EXPECT_EQ(entry->contract.concurrency, Concurrency::kParallel);
  StatusOr<std::unique_ptr<Node>> node = registry.Create("fixture/Counter");
  ASSERT_TRUE(node.ok()) << node.status();
  EXPECT_NE(node->get(), nullptr);

  // A second load into the same registry is a no-op with the same result.
  StatusOr<const PluginInfo*> again =
      PluginLoader::Global().Load(path, registry);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(*again, *info);
  const auto loaded = PluginLoader::Global().loaded();
  EXPECT_NE(std::find(loaded.begin(), loaded.end(), *info), loaded.end());
}

TEST(PluginLoaderTest, SameLibraryRegistersIntoASecondRegistry) {
  NodeRegistry first, second;
  ASSERT_TRUE(PluginLoader::Global().Load(FixturePath("good"), first).ok());
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load(FixturePath("good"), second);
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_NE(second.Find("fixture/Counter"), nullptr);
}

TEST(PluginLoaderTest, NewRegistryAtAReusedAddressGetsRegisteredAgain) {
  // Registries are told apart by address; a new one may reuse the storage of
  // a destroyed one and must still receive the types.
  std::optional<NodeRegistry> registry;
  registry.emplace();
  ASSERT_TRUE(PluginLoader::Global().Load(FixturePath("good"), *registry).ok());
  registry.reset();
  registry.emplace();
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load(FixturePath("good"), *registry);
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_NE(registry->Find("fixture/Counter"), nullptr);
  EXPECT_EQ((*info)->node_types.size(), 2u);
}

TEST(PluginLoaderTest, FindsByNameOnPluginPathInOrder) {
  const std::string missing_dir = "/nonexistent/rir-plugins";
  ScopedPluginPath env(missing_dir + "::" + RIR_FIXTURE_PLUGIN_DIR);
  const std::vector<std::string> search = PluginLoader::Global().SearchPath();
  ASSERT_GE(search.size(), 3u);
  EXPECT_EQ(search[0], missing_dir);  // empty entries are skipped
  EXPECT_EQ(search[1], RIR_FIXTURE_PLUGIN_DIR);
  EXPECT_EQ(search[2], RIR_PLUGIN_BUILD_DIR);
  EXPECT_EQ(search.back(), RIR_PLUGIN_INSTALL_DIR);

  StatusOr<std::string> found = PluginLoader::Global().Find("fixture_good");
  ASSERT_TRUE(found.ok()) << found.status();
  EXPECT_EQ(*found, fs::canonical(FixturePath("good")).string());

  NodeRegistry registry;
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load("fixture_good", registry);
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_EQ((*info)->name, "fixture_good");
}

TEST(PluginLoaderTest, UnknownNameListsEveryFolderTried) {
  ScopedPluginPath env("/nonexistent/a:/nonexistent/b");
  NodeRegistry registry;
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load("no_such_domain", registry);
  ASSERT_FALSE(info.ok());
  EXPECT_EQ(info.status().code(), StatusCode::kNotFound);
  const std::string message = info.status().ToString();
  EXPECT_TRUE(Contains(message, "librir_no_such_domain.so")) << message;
  EXPECT_TRUE(Contains(message, "/nonexistent/a")) << message;
  EXPECT_TRUE(Contains(message, "/nonexistent/b")) << message;
  EXPECT_TRUE(Contains(message, RIR_PLUGIN_BUILD_DIR)) << message;
}

TEST(PluginLoaderTest, MissingPathIsNotFound) {
  NodeRegistry registry;
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load("/nonexistent/librir_x.so", registry);
  ASSERT_FALSE(info.ok());
  EXPECT_EQ(info.status().code(), StatusCode::kNotFound);
  EXPECT_TRUE(Contains(info.status().ToString(), "/nonexistent/librir_x.so"));
}

TEST(PluginLoaderTest, TextFileIsNotALoadableLibrary) {
  const fs::path dir =
      fs::temp_directory_path() / fs::unique_path("rir-loader-%%%%-%%%%");
  fs::create_directories(dir);
  const std::string path = (dir / "librir_garbage.so").string();
  std::ofstream(path) << "this is not an ELF file\n";
  NodeRegistry registry;
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load(path, registry);
  fs::remove_all(dir);
  ASSERT_FALSE(info.ok());
  EXPECT_EQ(info.status().code(), StatusCode::kInvalidArgument);
  const std::string message = info.status().ToString();
  EXPECT_TRUE(Contains(message, path)) << message;
  EXPECT_TRUE(Contains(message, "not a loadable library")) << message;
  // The dynamic loader's own explanation is passed on.
  EXPECT_TRUE(Contains(message, "dlerror")) << message;
}

TEST(PluginLoaderTest, LibraryWithoutHeaderIsRefused) {
  NodeRegistry registry;
  const std::string path = FixturePath("no_header");
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load(path, registry);
  ASSERT_FALSE(info.ok());
  EXPECT_EQ(info.status().code(), StatusCode::kNotFound);
  const std::string message = info.status().ToString();
  EXPECT_TRUE(Contains(message, fs::canonical(path).string())) << message;
  EXPECT_TRUE(Contains(message, "rir_plugin_header")) << message;
}

TEST(PluginLoaderTest, WrongAbiVersionIsRefusedBeforeRegistration) {
  NodeRegistry registry;
  const std::string path = FixturePath("wrong_abi");
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load(path, registry);
  ASSERT_FALSE(info.ok());
  EXPECT_EQ(info.status().code(), StatusCode::kFailedPrecondition);
  const std::string message = info.status().ToString();
  EXPECT_TRUE(Contains(message, fs::canonical(path).string())) << message;
  EXPECT_TRUE(Contains(message, "abi_version = 999")) << message;
  EXPECT_TRUE(Contains(
      message, "abi_version = " + std::to_string(RIR_PLUGIN_ABI_VERSION)))
      << message;
  EXPECT_EQ(registry.Find("fixture/NeverRegistered"), nullptr);

  // Refused again, with the same error, on a second attempt.
  StatusOr<const PluginInfo*> again =
      PluginLoader::Global().Load(path, registry);
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.status().ToString(), message);
  for (const PluginInfo* loaded : PluginLoader::Global().loaded()) {
    EXPECT_NE(loaded->name, "fixture_wrong_abi");
  }
}

TEST(PluginLoaderTest, MissingRegistrationSymbolIsRefused) {
  NodeRegistry registry;
  const std::string path = FixturePath("no_register");
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load(path, registry);
  ASSERT_FALSE(info.ok());
  EXPECT_EQ(info.status().code(), StatusCode::kNotFound);
  const std::string message = info.status().ToString();
  EXPECT_TRUE(Contains(message, fs::canonical(path).string())) << message;
  EXPECT_TRUE(Contains(message, "rir_plugin_register")) << message;
}

TEST(PluginLoaderTest, DuplicateNodeTypeFailsRegistration) {
  NodeRegistry registry;
  ASSERT_TRUE(PluginLoader::Global().Load(FixturePath("good"), registry).ok());
  const std::string path = FixturePath("duplicate");
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load(path, registry);
  ASSERT_FALSE(info.ok());
  EXPECT_EQ(info.status().code(), StatusCode::kAlreadyExists);
  const std::string message = info.status().ToString();
  EXPECT_TRUE(Contains(message, fs::canonical(path).string())) << message;
  EXPECT_TRUE(Contains(message, "fixture/Counter")) << message;
  EXPECT_TRUE(Contains(message, fs::canonical(FixturePath("good")).string()))
      << message;
  // The first registration stays in place.
  const NodeTypeEntry* entry = registry.Find("fixture/Counter");
  ASSERT_NE(entry, nullptr);
  EXPECT_EQ(entry->library, fs::canonical(FixturePath("good")).string());
}

TEST(PluginLoaderTest, ThrowingRegistrationBecomesInternalError) {
  NodeRegistry registry;
  const std::string path = FixturePath("throw_register");
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load(path, registry);
  ASSERT_FALSE(info.ok());
  EXPECT_EQ(info.status().code(), StatusCode::kInternal);
  const std::string message = info.status().ToString();
  EXPECT_TRUE(Contains(message, fs::canonical(path).string())) << message;
  EXPECT_TRUE(Contains(message, "fixture: registration exploded")) << message;
  // The type registered before the throw stays usable: the library was kept.
  const NodeTypeEntry* entry = registry.Find("fixture/BeforeThrow");
  ASSERT_NE(entry, nullptr);
  EXPECT_EQ(entry->library, fs::canonical(path).string());
  StatusOr<std::unique_ptr<Node>> node = registry.Create("fixture/BeforeThrow");
  ASSERT_TRUE(node.ok()) << node.status();
  // A repeated load returns the same error instead of registering twice.
  StatusOr<const PluginInfo*> again =
      PluginLoader::Global().Load(path, registry);
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.status().ToString(), message);
}

TEST(PluginLoaderTest, LoadAllReportsEveryBadLibraryAndLoadsTheRest) {
  ScopedPluginPath env(RIR_FIXTURE_PLUGIN_DIR);
  NodeRegistry registry;
  Status status = PluginLoader::Global().LoadAll(registry);
  ASSERT_FALSE(status.ok());
  const std::string message = status.ToString();
  EXPECT_TRUE(Contains(message, "librir_fixture_wrong_abi.so")) << message;
  EXPECT_TRUE(Contains(message, "librir_fixture_no_register.so")) << message;
  EXPECT_TRUE(Contains(message, "librir_fixture_no_header.so")) << message;
  EXPECT_TRUE(Contains(message, "librir_fixture_throw_register.so")) << message;
  // duplicate and good both register fixture/Counter: exactly one loses.
  const bool dup_failed =
      Contains(message, "librir_fixture_duplicate.so: registration failed");
  const bool good_failed =
      Contains(message, "librir_fixture_good.so: registration failed");
  EXPECT_NE(dup_failed, good_failed) << message;
  EXPECT_NE(registry.Find("fixture/Counter"), nullptr);
  EXPECT_NE(registry.Find("fixture/ThrowInOpen"), nullptr);
}

}  // namespace
}  // namespace rir
