// What a plugin library says about itself, readable without instantiating anything:
// name, kind, ports with their message types, and parameters with their schema.
//
// A plugin library exports four C symbols (see SELFMOTION_COMPONENT in component.hpp):
//   selfmotion_plugin_abi_version  uint32_t(void)                 read first, never changes shape
//   selfmotion_plugin_manifest     const PluginManifest*(void)    only read when the ABI matches
//   selfmotion_plugin_create       void*(void)                    a new instance of the plugin
//   selfmotion_plugin_destroy      void(void*)                    deletes one
// The loader refuses a library whose ABI version differs from kPluginAbiVersion.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "selfmotion/runtime/messages.hpp"
#include "selfmotion/runtime/parameters.hpp"
#include "selfmotion/runtime/status.hpp"

#ifndef SELFMOTION_PLUGIN_ABI_VERSION
#define SELFMOTION_PLUGIN_ABI_VERSION 4
#endif

namespace selfmotion {

// Bumped whenever PluginManifest, Component or ControlLaw change layout or virtuals.
inline constexpr std::uint32_t kPluginAbiVersion = SELFMOTION_PLUGIN_ABI_VERSION;

enum class PluginKind { kComponent, kControlLaw };
const char* to_string(PluginKind kind);

struct PortSpec {
  std::string name;
  const MessageType* type = nullptr;
  std::string description;
  bool required = true;  // inputs only: an unconnected required input is a graph error
  // Outputs only: the simulation's ground truth (the simulator's true distances), which no
  // control-side node may read (ManifestBuilder::ground_truth, the validator's truth firewall).
  bool ground_truth = false;
};

// A named value a control law reports every cycle beside its torques (the arm angle, a null-space
// coordinate, ...): the controller's status carries it by name to the recorder, the viewer, the
// ROS 2 bridge and the run's summary. A law declares at most kMaxDiagnostics of them.
inline constexpr std::size_t kMaxDiagnostics = 8;
inline constexpr std::size_t kMaxDiagnosticName = 15;  // characters: [A-Za-z0-9_], a letter first
struct DiagnosticSpec {
  std::string name;
  std::string unit;  // SI ("rad", "m", "N", "N m"); empty: dimensionless
  std::string description;
};

struct PluginManifest {
  std::string name;
  PluginKind kind = PluginKind::kComponent;
  std::string description;
  std::vector<PortSpec> inputs;
  std::vector<PortSpec> outputs;
  std::vector<ParamSpec> params;
  std::vector<ParamRule> rules;  // cross-parameter and file checks (parameters.hpp)
  // The simulation side (the simulated arm, simulated sensors): the only nodes that may read the
  // graph's world: file. Every other node is control side and knows the world only through its
  // inputs and the known: fixtures (the validator's truth firewall, docs/ARCHITECTURE.md).
  bool simulation = false;
  // Judges or records a run (task monitor, recorder): it has no outputs, so it may read the
  // simulation's ground truth without the control side learning of it.
  bool observer = false;
  // A control law's diagnostics, in the order of ControlOutput::diagnostics (control_law.hpp).
  std::vector<DiagnosticSpec> diagnostics;

  const PortSpec* find_input(const std::string& port) const;
  const PortSpec* find_output(const std::string& port) const;
  const ParamSpec* find_param(const std::string& param) const;
};

// Fluent construction of a manifest in a plugin's source file.
class ManifestBuilder {
 public:
  ManifestBuilder(std::string name, PluginKind kind, std::string description);

  template <class T>
  ManifestBuilder& input(std::string name, std::string description, bool required = true) {
    m_.inputs.push_back({std::move(name), &MessageTraits<T>::type(), std::move(description), required});
    return *this;
  }
  template <class T>
  ManifestBuilder& output(std::string name, std::string description) {
    m_.outputs.push_back({std::move(name), &MessageTraits<T>::type(), std::move(description), false});
    return *this;
  }
  ManifestBuilder& param(ParamSpec spec);
  // Shorthands for the common cases; a range of [min, max] applies to numbers and list elements.
  ManifestBuilder& param_double(std::string name, std::optional<double> def, double min, double max,
                                std::string unit, std::string description);
  ManifestBuilder& param_int(std::string name, std::optional<std::int64_t> def, std::int64_t min,
                             std::int64_t max, std::string description);
  ManifestBuilder& param_bool(std::string name, std::optional<bool> def, std::string description);
  ManifestBuilder& param_string(std::string name, std::optional<std::string> def,
                                std::vector<std::string> choices, std::string description);
  ManifestBuilder& param_doubles(std::string name, std::optional<std::vector<double>> def,
                                 std::optional<std::size_t> size, double min, double max,
                                 std::string unit, std::string description);

  // The last declared parameter's unit ("ms", "cycles"), for the shorthands that take none
  // (param_int); shown by `plugins --describe` and in the pages' tables.
  ManifestBuilder& unit(std::string unit);
  // The last declared parameter takes this graph section entry when a node leaves it unset
  // ("robot.urdf"; ParamSpec::section). A name outside the known sections, or a world.* entry
  // of a manifest not marked simulation(), is a programming error: build() throws.
  ManifestBuilder& from_section(std::string entry);
  // Marks the plugin as part of the simulation (PluginManifest::simulation).
  ManifestBuilder& simulation();
  // Marks the last declared output as the simulation's ground truth (PortSpec::ground_truth);
  // only a simulation() manifest may have one: build() throws otherwise.
  ManifestBuilder& ground_truth();
  // Marks the plugin as an observer (PluginManifest::observer); one with outputs is a
  // programming error: build() throws.
  ManifestBuilder& observer();
  // Declares a control law's next diagnostic (DiagnosticSpec); a component's, a bad name, a
  // repeated one or more than kMaxDiagnostics are programming errors: build() throws.
  ManifestBuilder& diagnostic(std::string name, std::string unit, std::string description);

  // Rules over the parameters (parameters.hpp): checked by `selfmotion validate` at the
  // parameter's place and by the runtime before configure. A rule naming a parameter the
  // manifest does not declare is a programming error: build() throws std::logic_error.
  ManifestBuilder& rule(ParamRule rule);
  ManifestBuilder& rule_less(std::string a, std::string b, std::string message = {});
  ManifestBuilder& rule_multiple_of(std::string list, std::size_t k, std::size_t min_groups = 0,
                                    std::string message = {});
  ManifestBuilder& rule_count_matches(std::string list, std::string other, std::size_t per, std::ptrdiff_t offset,
                                      std::string message = {});

  PluginManifest build() const;

 private:
  PluginManifest m_;
};

// The manifest's rules over `params` as one Status: Ok, or Invalid listing every violation
// ("parameter 'd_lim': expected d_lim < d_safe, got ..."). What a component's configure()
// calls when it is configured without the runtime's own check (a test's Context).
Status check_param_rules(const PluginManifest& manifest, const Parameters& params,
                         const PathResolver& resolve = [](const std::string& p) { return p; });

}  // namespace selfmotion

// Entry-point signatures; the export macros check each definition against these at compile time.
extern "C" {
using selfmotion_plugin_abi_version_fn = std::uint32_t (*)();
using selfmotion_plugin_manifest_fn = const selfmotion::PluginManifest* (*)();
using selfmotion_plugin_create_fn = void* (*)();
using selfmotion_plugin_destroy_fn = void (*)(void*);
}

// Exports the four entry points for plugin class Class deriving from Base. Class must have a
// static `selfmotion::PluginManifest manifest()`.
#define SELFMOTION_PLUGIN_ENTRY_POINTS(Base, Class)                                           \
  extern "C" __attribute__((visibility("default"))) std::uint32_t                              \
  selfmotion_plugin_abi_version() {                                                          \
    return SELFMOTION_PLUGIN_ABI_VERSION;                                                    \
  }                                                                                          \
  extern "C" __attribute__((visibility("default"))) const selfmotion::PluginManifest*         \
  selfmotion_plugin_manifest() {                                                             \
    static const selfmotion::PluginManifest manifest = Class::manifest();                    \
    return &manifest;                                                                        \
  }                                                                                          \
  extern "C" __attribute__((visibility("default"))) void* selfmotion_plugin_create() {        \
    return static_cast<Base*>(new Class());                                                  \
  }                                                                                          \
  extern "C" __attribute__((visibility("default"))) void selfmotion_plugin_destroy(void* p) { \
    delete static_cast<Base*>(p);                                                            \
  }                                                                                          \
  static_assert(std::is_same_v<decltype(&selfmotion_plugin_abi_version),                     \
                               selfmotion_plugin_abi_version_fn> &&                          \
                std::is_same_v<decltype(&selfmotion_plugin_manifest),                        \
                               selfmotion_plugin_manifest_fn> &&                             \
                std::is_same_v<decltype(&selfmotion_plugin_create),                          \
                               selfmotion_plugin_create_fn> &&                               \
                std::is_same_v<decltype(&selfmotion_plugin_destroy),                         \
                               selfmotion_plugin_destroy_fn>,                                \
                "plugin entry points do not match their declared signatures")
