// The experiment spec of `selfmotion experiment` (docs/EXPERIMENT.md, "The spec"): read, checked
// against its schema, every run's graph loaded and validated with its overrides, all before the
// first run starts. Every problem goes to the diagnostics at once, with the spec's FILE:LINE:COL.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scene_study.hpp"
#include "selfmotion/runtime/graph.hpp"

namespace selfmotion::cli {

// One `expect:` entry, parsed at load: true/false, ">= x", "<= x", "== x" (or a bare number),
// "lo .. hi" (inclusive), or a word a string key must equal (outcome: done).
struct Expectation {
  enum class Kind { kBool, kGe, kLe, kEq, kRange, kWord };
  std::string key;
  std::string text;  // as written
  Kind kind = Kind::kEq;
  bool flag = false;
  double a = 0, b = 0;
  // Checks the run's summary; `why` says what was found against what was expected.
  bool check(const nlohmann::json& summary, std::string& why) const;
};

struct ExperimentRun {
  std::string name, label;
  std::string graph;                // path, relative to the spec made absolute-or-as-given
  std::vector<std::string> sets;    // the run's own overrides
  std::vector<Expectation> expect;
  SourceLocation where;
  bool validated = false;           // its graph loaded and validated without a problem
  bool has_recorder = false;        // a node `recorder` (plugin recorder): its output_dir is set
  // Recorder inputs that are connected in the run's graph, with their CSV columns (empty when
  // the message type has no known CSV layout: the columns are then checked after the run).
  std::map<std::string, std::vector<std::string>> recorded;
  // Scene studies: the parameters that take the scene file (`scene: [sim.scene, ...]`).
  std::vector<std::string> scene_params;
  SourceLocation scene_where;
  // Integer parameters named *_port in the run's graph, as validated: `--jobs` shifts them for
  // each parallel slot so that runs side by side never share a bus port.
  std::vector<std::pair<std::string, long long>> ports;
};

struct Agreement {
  std::vector<std::string> runs;
  std::string key;
  double within = 0;
};

struct Plot {
  std::string file, title, input, column, ylabel;
  double scale = 1;
  std::vector<std::pair<std::string, double>> lines;
  std::vector<std::string> runs;  // empty: every run
  SourceLocation where, input_where, column_where;
};

struct ExperimentSpec {
  std::string name;
  std::vector<ExperimentRun> runs;
  std::vector<Agreement> agree;
  std::vector<Plot> plots;
  SceneStudy study;  // `scenes:`: every run on every drawn scene (docs/BENCHMARK.md)
};

// Reads and checks `file`; the CLI's --set overrides `sets` apply to every run after its own.
// Graph diagnostics come prefixed with the run's name ("run 'set1': FILE:LINE:COL: ...").
// Returns every problem as one line each in `errors` (empty: the spec is good).
ExperimentSpec load_experiment_spec(const std::string& file, const std::vector<std::string>& sets,
                                    std::vector<std::string>& errors);

// Why a run did not succeed ("" when it did), from its wait status (std::system's; -1: not
// started) and its summary (nullptr: none written): a non-zero exit or a signal, an `outcome`
// present and other than "done" (unless `outcome_expected`: the run's expect: names the outcome,
// e.g. a baseline that must stall), a non-empty `fault`.
std::string run_failure(int status, const nlohmann::json* summary, bool outcome_expected = false);

// `text` as a YAML single-quoted scalar (for --set values that may hold any character).
std::string yaml_quoted(const std::string& text);

// The recorder's output_dir override that `selfmotion experiment` gives a run recording into `dir`.
std::string recorder_override(const std::string& dir);

}  // namespace selfmotion::cli
