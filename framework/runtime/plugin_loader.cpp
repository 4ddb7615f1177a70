#include "selfmotion/runtime/plugin_loader.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <system_error>

namespace selfmotion {

namespace fs = std::filesystem;

std::shared_ptr<PluginLibrary> PluginLibrary::open(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw PluginError(path.string() + ": no such plugin library");
  // RTLD_NODELETE: closing the handle leaves the code mapped. The libraries a plugin pulls in
  // keep static registries (OctoMap's tree-type prototypes, say) whose objects outlive any
  // unload; unmapped under them, they show as leaks under ASan, and C++ libraries with such
  // statics do not unload cleanly anyway.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (!handle) throw PluginError(path.string() + ": cannot load: " + dlerror());

  std::shared_ptr<PluginLibrary> lib(new PluginLibrary());
  lib->path_ = path;
  lib->handle_ = handle;  // from here on the destructor closes it

  auto symbol = [&](const char* name) {
    dlerror();
    void* s = dlsym(handle, name);
    if (!s) {
      throw PluginError(path.string() + ": not a selfmotion plugin: missing symbol '" + name +
                        "' (define it with SELFMOTION_COMPONENT or SELFMOTION_CONTROL_LAW)");
    }
    return s;
  };
  const auto abi_version = reinterpret_cast<selfmotion_plugin_abi_version_fn>(symbol("selfmotion_plugin_abi_version"));
  const std::uint32_t abi = abi_version();
  if (abi != kPluginAbiVersion) {
    throw PluginError(path.string() + ": plugin ABI version " + std::to_string(abi) +
                      ", but this selfmotion runtime has ABI version " + std::to_string(kPluginAbiVersion) +
                      ": rebuild the plugin against this selfmotion");
  }
  const auto manifest = reinterpret_cast<selfmotion_plugin_manifest_fn>(symbol("selfmotion_plugin_manifest"));
  lib->create_ = reinterpret_cast<selfmotion_plugin_create_fn>(symbol("selfmotion_plugin_create"));
  lib->destroy_ = reinterpret_cast<selfmotion_plugin_destroy_fn>(symbol("selfmotion_plugin_destroy"));
  lib->manifest_ = manifest();
  if (!lib->manifest_ || lib->manifest_->name.empty()) throw PluginError(path.string() + ": empty plugin manifest");
  return lib;
}

PluginLibrary::~PluginLibrary() {
  if (handle_) dlclose(handle_);
}

std::vector<fs::path> default_plugin_dirs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("SELFMOTION_PLUGIN_PATH")) {
    std::string s = env;
    std::size_t start = 0;
    while (start <= s.size()) {
      const std::size_t end = std::min(s.find(':', start), s.size());
      if (end > start) dirs.emplace_back(s.substr(start, end - start));
      start = end + 1;
    }
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back((exe.parent_path() / ".." / "lib" / "selfmotion" / "plugins").lexically_normal());
  return dirs;
}

PluginRegistry::PluginRegistry(std::vector<fs::path> extra_dirs) : dirs_(default_plugin_dirs()) {
  dirs_.insert(dirs_.end(), extra_dirs.begin(), extra_dirs.end());
  std::vector<fs::path> seen;
  for (const auto& dir : dirs_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      if (entry.path().extension() == ".so") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      const fs::path canonical = fs::weakly_canonical(file, ec);
      if (std::find(seen.begin(), seen.end(), canonical) != seen.end()) continue;
      seen.push_back(canonical);
      try {
        libraries_.push_back(PluginLibrary::open(file));
      } catch (const PluginError& e) {
        problems_.push_back(e.what());
      }
    }
  }
}

std::shared_ptr<PluginLibrary> PluginRegistry::find(const std::string& name, PluginKind kind,
                                                    std::string& error) const {
  std::vector<std::shared_ptr<PluginLibrary>> matches;
  for (const auto& lib : libraries_) {
    if (lib->manifest().name == name) matches.push_back(lib);
  }
  if (matches.size() > 1) {
    error = "plugin '" + name + "' is declared twice: by " + matches[0]->path().string() + " and by " +
            matches[1]->path().string();
    return nullptr;
  }
  if (matches.empty()) {
    error = "unknown plugin '" + name + "' (searched:";
    for (const auto& d : dirs_) error.append(" ").append(d.string());
    error += ")";
    for (const auto& p : problems_) {
      if (p.find(name) != std::string::npos) error.append("; ").append(p);
    }
    return nullptr;
  }
  if (matches[0]->manifest().kind != kind) {
    error = "plugin '" + name + "' is a " + to_string(matches[0]->manifest().kind) + ", expected a " +
            to_string(kind);
    return nullptr;
  }
  return matches[0];
}

std::shared_ptr<PluginLibrary> PluginRegistry::find(const std::string& name, PluginKind kind) const {
  std::string error;
  auto lib = find(name, kind, error);
  if (!lib) throw PluginError(error);
  return lib;
}

}  // namespace selfmotion
