// The plugin loader through the real dlopen path: the project's own plugins by name, and each
// failure (missing library, missing symbol, ABI mismatch, duplicate name) with its message.
#include <gtest/gtest.h>

#include <cstdlib>

#include "selfmotion/runtime/component.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"

namespace selfmotion {
namespace {

const std::string kFixtures = FIXTURE_PLUGIN_DIR;
const std::string kBuiltIn = std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins";

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const PluginError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PluginLoader, LoadsBuiltInPluginByNameAndReadsManifestWithoutInstance) {
  PluginRegistry registry({kBuiltIn});
  auto lib = registry.find("ping", PluginKind::kComponent);
  const PluginManifest& m = lib->manifest();
  EXPECT_EQ(m.name, "ping");
  ASSERT_NE(m.find_output("out"), nullptr);
  EXPECT_STREQ(m.find_output("out")->type->name, "selfmotion::msgs::JointState");
  ASSERT_NE(m.find_param("amplitude"), nullptr);
  EXPECT_FALSE(m.find_param("amplitude")->required());

  auto instance = registry.create<Component>("relay", PluginKind::kComponent);
  EXPECT_TRUE(instance);
}

TEST(PluginLoader, MissingLibrary) {
  const std::string msg = message_of([] { PluginLibrary::open("/nonexistent/libselfmotion_x.so"); });
  EXPECT_NE(msg.find("/nonexistent/libselfmotion_x.so: no such plugin library"), std::string::npos) << msg;
}

TEST(PluginLoader, UnknownNameListsTheFoldersSearched) {
  PluginRegistry registry({kBuiltIn});
  const std::string msg = message_of([&] { registry.find("no_such_plugin", PluginKind::kComponent); });
  EXPECT_NE(msg.find("unknown plugin 'no_such_plugin' (searched:"), std::string::npos) << msg;
  EXPECT_NE(msg.find(kBuiltIn), std::string::npos) << msg;
}

TEST(PluginLoader, MissingSymbol) {
  const std::string path = kFixtures + "/no_entry/libfixture_no_entry_point.so";
  const std::string msg = message_of([&] { PluginLibrary::open(path); });
  EXPECT_NE(msg.find(path + ": not a selfmotion plugin: missing symbol 'selfmotion_plugin_abi_version'"),
            std::string::npos)
      << msg;
}

TEST(PluginLoader, AbiMismatchNamesBothVersions) {
  const std::string path = kFixtures + "/abi/libfixture_abi_mismatch.so";
  const std::string msg = message_of([&] { PluginLibrary::open(path); });
  EXPECT_NE(msg.find("plugin ABI version 999, but this selfmotion runtime has ABI version " +
                     std::to_string(kPluginAbiVersion)),
            std::string::npos)
      << msg;
}

TEST(PluginLoader, BrokenLibraryInSearchPathIsAProblemNotACrash) {
  PluginRegistry registry({kFixtures + "/abi", kBuiltIn});
  bool reported = false;
  for (const auto& p : registry.problems()) reported = reported || p.find("ABI version 999") != std::string::npos;
  EXPECT_TRUE(reported);
  EXPECT_NO_THROW(registry.find("ping", PluginKind::kComponent));
}

TEST(PluginLoader, DuplicateNameNamesBothFiles) {
  PluginRegistry registry({kFixtures + "/twins"});
  const std::string msg = message_of([&] { registry.find("twin", PluginKind::kComponent); });
  EXPECT_NE(msg.find("plugin 'twin' is declared twice: by "), std::string::npos) << msg;
  EXPECT_NE(msg.find("libfixture_twin_a.so"), std::string::npos) << msg;
  EXPECT_NE(msg.find("libfixture_twin_b.so"), std::string::npos) << msg;
}

TEST(PluginLoader, WrongKindIsRefused) {
  PluginRegistry registry({kBuiltIn});
  const std::string msg = message_of([&] { registry.find("ping", PluginKind::kControlLaw); });
  EXPECT_NE(msg.find("plugin 'ping' is a component, expected a control_law"), std::string::npos) << msg;
}

TEST(PluginLoader, EnvironmentPathIsSearchedFirst) {
  setenv("SELFMOTION_PLUGIN_PATH", (kFixtures + "/good").c_str(), 1);
  const auto dirs = default_plugin_dirs();
  unsetenv("SELFMOTION_PLUGIN_PATH");
  ASSERT_GE(dirs.size(), 2u);
  EXPECT_EQ(dirs[0], kFixtures + "/good");
}

}  // namespace
}  // namespace selfmotion
