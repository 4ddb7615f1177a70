// `selfmotion plugins --describe NAME --markdown`: a plugin's parameters (and ports) as the
// Markdown tables of its page (docs/components/NAME.md, docs/CONTROL_LAWS.md), from the
// manifest alone. docs/components/update_tables.sh pastes them between the pages' markers.
#pragma once

#include <string>

#include "selfmotion/runtime/manifest.hpp"

namespace selfmotion::cli {

// "| parameter | default | range | description |" and one row per parameter, in the manifest's
// order; a parameter that takes a graph section entry shows it: "required (graph: `robot.urdf`)".
std::string parameters_markdown(const PluginManifest& manifest);

// "| port | direction | type | description |": the inputs, then the outputs.
std::string ports_markdown(const PluginManifest& manifest);

// A parameter's default as `plugins --describe` prints it: the value, `""` for an empty string.
std::string default_text(const ParamValue& value);

}  // namespace selfmotion::cli
