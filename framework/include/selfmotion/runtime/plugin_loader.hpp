// Finds and loads plugin libraries (components and control laws) with dlopen.
//
// Search path, first match of a file wins, every folder is scanned:
//   1. the folders in $SELFMOTION_PLUGIN_PATH (colon-separated)
//   2. <folder of the running executable>/../lib/selfmotion/plugins  (build tree and install tree)
//   3. extra folders given by the caller
// Two libraries declaring the same plugin name is an error that names both files.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "selfmotion/runtime/manifest.hpp"

namespace selfmotion {

// One opened plugin library; closing it (destructor) releases the handle, so instances must be
// destroyed first (PluginInstance keeps its library alive). The code itself stays mapped until
// the process ends (RTLD_NODELETE): a plugin's libraries may hold static objects.
class PluginLibrary {
 public:
  // Opens `path` and checks the entry points and the ABI version. Throws PluginError.
  static std::shared_ptr<PluginLibrary> open(const std::filesystem::path& path);
  ~PluginLibrary();

  const std::filesystem::path& path() const { return path_; }
  const PluginManifest& manifest() const { return *manifest_; }
  void* create() const { return create_(); }
  void destroy(void* instance) const { destroy_(instance); }

 private:
  PluginLibrary() = default;
  std::filesystem::path path_;
  void* handle_ = nullptr;
  const PluginManifest* manifest_ = nullptr;
  selfmotion_plugin_create_fn create_ = nullptr;
  selfmotion_plugin_destroy_fn destroy_ = nullptr;
};

class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An instance of a plugin, destroyed through its own library.
template <class Base>
class PluginInstance {
 public:
  PluginInstance() = default;
  PluginInstance(std::shared_ptr<PluginLibrary> lib, Base* object) : lib_(std::move(lib)), object_(object) {}
  ~PluginInstance() { reset(); }
  PluginInstance(PluginInstance&& o) noexcept : lib_(std::move(o.lib_)), object_(o.object_) { o.object_ = nullptr; }
  PluginInstance& operator=(PluginInstance&& o) noexcept {
    if (this != &o) {
      reset();
      lib_ = std::move(o.lib_);
      object_ = o.object_;
      o.object_ = nullptr;
    }
    return *this;
  }
  void reset() {
    if (object_) lib_->destroy(object_);
    object_ = nullptr;
    lib_.reset();
  }
  Base* get() const { return object_; }
  Base* operator->() const { return object_; }
  explicit operator bool() const { return object_ != nullptr; }
  const PluginLibrary& library() const { return *lib_; }

 private:
  std::shared_ptr<PluginLibrary> lib_;
  Base* object_ = nullptr;
};

class PluginRegistry {
 public:
  // Scans the default search path plus `extra_dirs`. Libraries that fail to open are kept as
  // problems (reported by `selfmotion plugins` and when their name is looked up).
  explicit PluginRegistry(std::vector<std::filesystem::path> extra_dirs = {});

  const std::vector<std::filesystem::path>& search_path() const { return dirs_; }
  const std::vector<std::shared_ptr<PluginLibrary>>& libraries() const { return libraries_; }
  const std::vector<std::string>& problems() const { return problems_; }

  // The library declaring `name` (of `kind`), or throws PluginError: not found (listing the
  // folders searched), declared twice (naming both files), or of another kind.
  std::shared_ptr<PluginLibrary> find(const std::string& name, PluginKind kind) const;
  // Non-throwing lookup for the validator: nullptr and `error` filled in.
  std::shared_ptr<PluginLibrary> find(const std::string& name, PluginKind kind, std::string& error) const;

  template <class Base>
  PluginInstance<Base> create(const std::string& name, PluginKind kind) const {
    auto lib = find(name, kind);
    return PluginInstance<Base>(lib, static_cast<Base*>(lib->create()));
  }

 private:
  std::vector<std::filesystem::path> dirs_;
  std::vector<std::shared_ptr<PluginLibrary>> libraries_;
  std::vector<std::string> problems_;
};

// The default search folders (1 and 2 above).
std::vector<std::filesystem::path> default_plugin_dirs();

}  // namespace selfmotion
