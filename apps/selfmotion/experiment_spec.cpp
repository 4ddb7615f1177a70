// The experiment spec's schema and its checks (experiment_spec.hpp).
#include "experiment_spec.hpp"

#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "selfmotion/recording/csv_format.hpp"
#include "selfmotion/runtime/messages.hpp"

namespace selfmotion::cli {

namespace {

namespace fs = std::filesystem;

// The recorder's CSV columns per message type (the recording format, selfmotion/recording/csv_format.hpp).
template <class T>
void add_columns(std::map<std::string, std::vector<std::string>>& table) {
  std::vector<std::string> columns;
  std::stringstream header(recording::csv_header<T>());
  std::string line, c;
  std::getline(header, line);
  std::stringstream cells(line);
  while (std::getline(cells, c, ',')) columns.push_back(c);
  table[MessageTraits<T>::type().name] = columns;
}

const std::map<std::string, std::vector<std::string>>& csv_columns() {
  static const auto table = [] {
    std::map<std::string, std::vector<std::string>> t;
    add_columns<msg::JointState>(t);
    add_columns<msg::JointCommand>(t);
    add_columns<msg::CartesianReference>(t);
    add_columns<msg::DistanceReport>(t);
    add_columns<msg::ControllerStatus>(t);
    add_columns<msg::SimTruth>(t);
    add_columns<msg::Health>(t);
    return t;
  }();
  return table;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

// A number that is the whole of `text` (after trimming blanks).
bool to_number(std::string text, double& out) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  std::size_t start = 0;
  while (start < text.size() && std::isspace(static_cast<unsigned char>(text[start]))) ++start;
  text = text.substr(start);
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && errno != ERANGE && std::isfinite(out);
}

class SpecReader {
 public:
  SpecReader(std::string file, std::vector<std::string>& errors) : file_(std::move(file)), errors_(errors) {}

  SourceLocation at(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    return SourceLocation{file_, m.line >= 0 ? m.line + 1 : 0, m.column >= 0 ? m.column + 1 : 0};
  }
  void error(const YAML::Node& n, const std::string& message) { error(at(n), message); }
  void error(const SourceLocation& where, const std::string& message) { found_.push_back(Diagnostic{where, message}); }

  // The spec's own problems in the order of the file.
  void flush() {
    std::stable_sort(found_.begin(), found_.end(), [](const Diagnostic& a, const Diagnostic& b) {
      return std::pair(a.where.line, a.where.column) < std::pair(b.where.line, b.where.column);
    });
    for (const auto& d : found_) errors_.push_back(d.str());
    found_.clear();
  }

  // `n` is a map whose keys are all in `allowed` and hold every one of `required`.
  bool keys(const YAML::Node& n, const std::string& what, const std::vector<std::string>& allowed,
            const std::vector<std::string>& required) {
    if (!n.IsMap()) {
      error(n, what + ": expected a map with keys " + join(allowed));
      return false;
    }
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : "?";
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        error(it->first, what + ": unknown key '" + key + "' (valid: " + join(allowed) + ")");
      }
    }
    for (const auto& r : required) {
      if (!n[r]) error(n, what + ": missing key '" + r + "'");
    }
    return true;
  }

  bool string(const YAML::Node& n, const std::string& what, std::string& out) {
    if (!n.IsScalar()) {
      error(n, what + ": expected a string");
      return false;
    }
    out = n.Scalar();
    if (out.empty()) {
      error(n, what + ": must not be empty");
      return false;
    }
    return true;
  }

  bool number(const YAML::Node& n, const std::string& what, double& out) {
    if (!n.IsScalar() || !to_number(n.Scalar(), out)) {
      error(n, what + ": expected a number" + (n.IsScalar() ? ", got '" + n.Scalar() + "'" : std::string()));
      return false;
    }
    return true;
  }

  bool strings(const YAML::Node& n, const std::string& what, std::vector<std::string>& out) {
    if (!n.IsSequence()) {
      error(n, what + ": expected a list of strings");
      return false;
    }
    bool ok = true;
    for (std::size_t i = 0; i < n.size(); ++i) {
      std::string s;
      if (string(n[i], what + "[" + std::to_string(i) + "]", s)) out.push_back(s);
      else ok = false;
    }
    return ok;
  }

  // [lo, hi] with lo <= hi, or one number (lo = hi).
  bool range(const YAML::Node& n, const std::string& what, Range& out) {
    double v = 0;
    if (n.IsScalar()) {
      if (!number(n, what, v)) return false;
      out = {v, v};
      return true;
    }
    if (!n.IsSequence() || n.size() != 2) {
      error(n, what + ": expected [LO, HI] or a number");
      return false;
    }
    double lo = 0, hi = 0;
    if (!number(n[0], what + "[0]", lo) || !number(n[1], what + "[1]", hi)) return false;
    if (lo > hi) {
      error(n, what + ": the range is empty (LO > HI)");
      return false;
    }
    out = {lo, hi};
    return true;
  }

  bool vector3(const YAML::Node& n, const std::string& what, Eigen::Vector3d& out) {
    if (!n.IsSequence() || n.size() != 3) {
      error(n, what + ": expected [x, y, z]");
      return false;
    }
    for (std::size_t i = 0; i < 3; ++i) {
      if (!number(n[i], what + "[" + std::to_string(i) + "]", out[static_cast<int>(i)])) return false;
    }
    return true;
  }

  // A number that must lie in [lo, hi].
  bool bounded(const YAML::Node& n, const std::string& what, double lo, double hi, double& out) {
    if (!number(n, what, out)) return false;
    if (out < lo || out > hi) {
      std::ostringstream m;
      m << what << ": expected a value in [" << lo << ", " << hi << "], got " << out;
      error(n, m.str());
      return false;
    }
    return true;
  }

  // A name that can be a folder of OUT.
  bool folder_name(const YAML::Node& n, const std::string& what, const std::string& name) {
    if (name == "." || name == ".." || name.find('/') != std::string::npos || name.find('\0') != std::string::npos) {
      error(n, what + " '" + name + "': must be a plain folder name (no '/', not '.' or '..')");
      return false;
    }
    return true;
  }

  bool expectation(const YAML::Node& key, const YAML::Node& value, const std::string& what, Expectation& e) {
    if (!key.IsScalar() || key.Scalar().empty()) {
      error(key, what + ": expected a summary key");
      return false;
    }
    e.key = key.Scalar();
    const std::string valid =
        "expected true, false, \">= X\", \"<= X\", \"== X\", a number, \"LO .. HI\", or a word (e.g. outcome: done)";
    if (!value.IsScalar()) {
      error(value, what + "." + e.key + ": " + valid);
      return false;
    }
    e.text = value.Scalar();
    const std::string& t = e.text;
    if (t == "true" || t == "false") {
      e.kind = Expectation::Kind::kBool;
      e.flag = t == "true";
      return true;
    }
    if (!t.empty() && std::all_of(t.begin(), t.end(), [](char c) { return (c >= 'a' && c <= 'z') || c == '_'; })) {
      e.kind = Expectation::Kind::kWord;
      return true;
    }
    const auto dots = t.find("..");
    if (dots != std::string::npos) {
      if (!to_number(t.substr(0, dots), e.a) || !to_number(t.substr(dots + 2), e.b)) {
        error(value, what + "." + e.key + ": '" + t + "': " + valid);
        return false;
      }
      if (e.a > e.b) {
        error(value, what + "." + e.key + ": '" + t + "': the range is empty (LO > HI)");
        return false;
      }
      e.kind = Expectation::Kind::kRange;
      return true;
    }
    e.kind = Expectation::Kind::kEq;
    std::string number = t;
    if (t.rfind(">=", 0) == 0) e.kind = Expectation::Kind::kGe;
    else if (t.rfind("<=", 0) == 0) e.kind = Expectation::Kind::kLe;
    if (t.rfind(">=", 0) == 0 || t.rfind("<=", 0) == 0 || t.rfind("==", 0) == 0) number = t.substr(2);
    if (!to_number(number, e.a)) {
      error(value, what + "." + e.key + ": '" + t + "': " + valid);
      return false;
    }
    return true;
  }

 private:
  std::string file_;
  std::vector<std::string>& errors_;
  std::vector<Diagnostic> found_;
};

// The `scenes:` section (docs/BENCHMARK.md, "The spec"). Paths resolve against the spec's folder.
void read_study(SpecReader& r, const YAML::Node& n, const std::string& file, SceneStudy& study) {
  study.present = true;
  study.where = r.at(n);
  if (!r.keys(n, "scenes",
              {"seed", "base", "urdf", "geometry", "reference", "classify", "d_safe", "d_lim", "wrist_clear_m",
               "tool_error_moving_m", "tool_error_rest_m", "families"},
              {"seed", "base", "geometry", "reference", "classify", "families"})) {
    return;
  }
  const fs::path dir = fs::path(file).parent_path();
  auto path = [&](const char* key, std::string& out) {
    if (!n[key] || !r.string(n[key], std::string("scenes.") + key, out)) return;
    out = fs::absolute(dir / out).lexically_normal().string();
    std::error_code ec;
    if (!fs::is_regular_file(out, ec)) r.error(n[key], std::string("scenes.") + key + ": " + out + ": no such file");
  };
  if (n["seed"]) {
    double seed = 0;
    if (r.bounded(n["seed"], "scenes.seed", 0, 9007199254740992.0, seed)) {
      if (seed != std::floor(seed)) r.error(n["seed"], "scenes.seed: expected a whole number");
      study.seed = static_cast<std::uint64_t>(seed);
    }
  }
  path("base", study.base_scene);
  path("urdf", study.urdf);
  path("geometry", study.geometry);
  if (n["reference"]) r.string(n["reference"], "scenes.reference", study.reference);
  if (n["classify"]) r.string(n["classify"], "scenes.classify", study.classify);
  if (n["d_safe"]) r.bounded(n["d_safe"], "scenes.d_safe", 0, 1, study.d_safe);
  if (n["d_lim"]) r.bounded(n["d_lim"], "scenes.d_lim", 0, 1, study.d_lim);
  if (n["wrist_clear_m"]) r.bounded(n["wrist_clear_m"], "scenes.wrist_clear_m", 0, 1, study.wrist_clear_m);
  if (n["tool_error_moving_m"]) r.bounded(n["tool_error_moving_m"], "scenes.tool_error_moving_m", 0, 1, study.tool_error_moving_m);
  if (n["tool_error_rest_m"]) r.bounded(n["tool_error_rest_m"], "scenes.tool_error_rest_m", 0, 1, study.tool_error_rest_m);
  const YAML::Node fams = n["families"];
  if (!fams) return;
  if (!fams.IsSequence() || fams.size() == 0) {
    r.error(fams, "scenes.families: expected a list of families (at least one)");
    return;
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < fams.size(); ++i) {
    const YAML::Node f = fams[i];
    const std::string what = "scenes.families[" + std::to_string(i) + "]";
    if (!r.keys(f, what,
                {"name", "kind", "count", "position", "normal", "thickness_m", "edge_m", "offset_m", "turn_deg",
                 "tilt_deg", "radius_m", "length_m", "time_s", "clearance_m", "moving", "speed_m_s", "dwell_s",
                 "travel_m"},
                {"name", "kind", "count"})) {
      continue;
    }
    SceneFamily fam;
    fam.where = r.at(f);
    if (f["name"] && r.string(f["name"], what + ".name", fam.name)) {
      if (!names.insert(fam.name).second) r.error(f["name"], what + ".name: family '" + fam.name + "' is named twice");
      else r.folder_name(f["name"], what + ".name", fam.name);
    }
    const std::string label = "family '" + (fam.name.empty() ? what : fam.name) + "'";
    std::string kind;
    if (f["kind"] && r.string(f["kind"], label + ": kind", kind)) {
      if (kind == "panel") fam.kind = FamilyKind::kPanel;
      else if (kind == "sphere") fam.kind = FamilyKind::kSphere;
      else if (kind == "capsule") fam.kind = FamilyKind::kCapsule;
      else r.error(f["kind"], label + ": kind: expected panel, sphere or capsule, got '" + kind + "'");
    }
    double count = 0;
    if (f["count"] && r.bounded(f["count"], label + ": count", 0, 10000, count)) {
      if (count != std::floor(count)) r.error(f["count"], label + ": count: expected a whole number");
      fam.count = static_cast<int>(count);
    }
    const bool panel = fam.kind == FamilyKind::kPanel;
    // Keys that belong to the other kind are refused, not ignored.
    for (const char* key : {"position", "normal", "thickness_m", "edge_m", "offset_m", "turn_deg", "tilt_deg"}) {
      if (f[key] && !panel) r.error(f[key], label + ": '" + key + "' is a panel's key (this family is a " + kind + ")");
    }
    for (const char* key : {"radius_m", "length_m", "time_s", "clearance_m", "moving", "speed_m_s", "dwell_s", "travel_m"}) {
      if (f[key] && panel) r.error(f[key], label + ": '" + key + "' is a sphere's or capsule's key (this family is a panel)");
    }
    if (f["length_m"] && fam.kind == FamilyKind::kSphere) r.error(f["length_m"], label + ": 'length_m' is a capsule's key");
    if (panel) {
      if (!f["position"] || !f["normal"]) r.error(f, label + ": a panel family needs position and normal (its reference pose)");
      if (f["position"]) r.vector3(f["position"], label + ": position", fam.position);
      if (f["normal"] && r.vector3(f["normal"], label + ": normal", fam.normal) && fam.normal.norm() < 1e-9) {
        r.error(f["normal"], label + ": normal: must not be zero");
      }
      if (f["thickness_m"]) r.bounded(f["thickness_m"], label + ": thickness_m", 1e-4, 10, fam.thickness_m);
      if (f["edge_m"] && r.range(f["edge_m"], label + ": edge_m", fam.edge_m) && fam.edge_m.lo <= 0) {
        r.error(f["edge_m"], label + ": edge_m: edges must be > 0");
      }
      if (f["offset_m"]) r.bounded(f["offset_m"], label + ": offset_m", 0, 10, fam.offset_m);
      if (f["turn_deg"]) r.bounded(f["turn_deg"], label + ": turn_deg", 0, 180, fam.turn_deg);
      if (f["tilt_deg"]) r.bounded(f["tilt_deg"], label + ": tilt_deg", 0, 90, fam.tilt_deg);
      study.families.push_back(fam);
      continue;
    }
    auto positive_range = [&](const char* key, Range& out) {
      if (f[key] && r.range(f[key], label + ": " + key, out) && out.lo <= 0) {
        r.error(f[key], label + ": " + key + ": must be > 0");
      }
    };
    positive_range("radius_m", fam.radius_m);
    positive_range("length_m", fam.length_m);
    if (f["time_s"] && r.range(f["time_s"], label + ": time_s", fam.time_s) && fam.time_s.lo < 0) {
      r.error(f["time_s"], label + ": time_s: must not be negative");
    }
    if (f["clearance_m"]) r.range(f["clearance_m"], label + ": clearance_m", fam.clearance_m);
    if (f["moving"]) {
      if (!f["moving"].IsScalar() || (f["moving"].Scalar() != "true" && f["moving"].Scalar() != "false")) {
        r.error(f["moving"], label + ": moving: expected true or false");
      } else {
        fam.moving = f["moving"].Scalar() == "true";
      }
    }
    for (const char* key : {"speed_m_s", "dwell_s", "travel_m"}) {
      if (f[key] && !fam.moving) r.error(f[key], label + ": '" + key + "' needs moving: true");
    }
    positive_range("speed_m_s", fam.speed_m_s);
    if (f["dwell_s"] && r.range(f["dwell_s"], label + ": dwell_s", fam.dwell_s) && fam.dwell_s.lo < 0) {
      r.error(f["dwell_s"], label + ": dwell_s: must not be negative");
    }
    if (f["travel_m"]) r.bounded(f["travel_m"], label + ": travel_m", 0.05, 10, fam.travel_m);
    study.families.push_back(fam);
  }
}

// The spec's own placement of a `set:` entry, for the diagnostics of the parameter it sets.
void relocate(GraphSpec& graph, const std::string& assignment, const SourceLocation& where) {
  const std::string file = "--set " + assignment;
  auto fix = [&](std::map<std::string, ParamEntry>& params) {
    for (auto& [name, entry] : params) {
      if (entry.where.file == file && entry.where.line == 0) entry.where = where;
    }
  };
  fix(graph.sections);
  for (NodeSpec& n : graph.nodes) {
    fix(n.params);
    for (HostedSpec& h : n.laws) fix(h.params);
  }
}

// Loads a run's graph as `selfmotion run` will run it and validates it; what the plots need
// (the recorder's inputs and their columns) goes into `run`.
void check_graph(ExperimentRun& run, const std::vector<SourceLocation>& set_where, const std::vector<std::string>& sets,
                 const std::string& study_scene, const PluginRegistry& plugins, std::vector<std::string>& errors) {
  const std::string prefix = "run '" + run.name + "': ";
  Diagnostics diag;
  GraphSpec graph = load_graph_file(run.graph, diag);
  if (!diag.empty()) {
    for (const auto& d : diag.list()) errors.push_back(prefix + d.str());
    return;
  }
  const NodeSpec* recorder = graph.find_node("recorder");
  run.has_recorder = recorder && recorder->plugin == "recorder";
  if (run.has_recorder) apply_override(graph, recorder_override("experiment-output/" + run.name), diag);
  for (std::size_t i = 0; i < run.sets.size(); ++i) {
    Diagnostics one;
    apply_override(graph, run.sets[i], one);
    // The entry's place in the spec, not a "--set" of the command line.
    for (const auto& d : one.list()) diag.error(set_where[i], "set: " + run.sets[i] + ": " + d.message);
    if (one.empty()) relocate(graph, run.sets[i], set_where[i]);
  }
  for (const auto& s : sets) apply_override(graph, s, diag);
  // In a study, the scene parameters get each drawn scene: here, the base scene stands in.
  for (const auto& p : run.scene_params) {
    Diagnostics one;
    const std::string assignment = p + "=" + yaml_quoted(study_scene);
    apply_override(graph, assignment, one);
    for (const auto& d : one.list()) diag.error(run.scene_where, "scene: " + p + ": " + d.message);
    if (one.empty()) relocate(graph, assignment, run.scene_where);
  }
  ResolvedGraph resolved;
  if (diag.empty()) resolved = validate_graph(graph, plugins, diag);
  for (const auto& d : diag.list()) errors.push_back(prefix + d.str());
  if (!diag.empty()) return;
  run.validated = true;
  for (const NodeSpec& node : graph.nodes) {
    for (const auto& [name, entry] : node.params) {
      if (name.size() < 5 || name.compare(name.size() - 5, 5, "_port") != 0 || !entry.value.IsScalar()) continue;
      char* end = nullptr;
      const long long v = std::strtoll(entry.value.Scalar().c_str(), &end, 10);
      if (end && *end == '\0' && !entry.value.Scalar().empty()) run.ports.push_back({node.name + "." + name, v});
    }
  }
  if (!run.has_recorder) return;
  const ResolvedNode* node = resolved.find("recorder");
  if (!node || !node->library) return;
  for (const ConnectionSpec& c : graph.connections) {
    if (c.to.node != "recorder") continue;
    for (const PortSpec& in : node->library->manifest().inputs) {
      if (in.name != c.to.port) continue;
      const auto it = csv_columns().find(in.type->name);
      auto& columns = run.recorded[in.name];
      columns = it == csv_columns().end() ? std::vector<std::string>{} : it->second;
      // A status names a column after each diagnostic of its controller's laws (the controller
      // gives them slots in the order of its laws: section).
      const ResolvedNode* from = resolved.find(c.from.node);
      if (in.type == &MessageTraits<msg::ControllerStatus>::type() && from) {
        for (const ResolvedPlugin& law : from->laws) {
          if (!law.library) continue;
          for (const DiagnosticSpec& d : law.library->manifest().diagnostics)
            if (std::find(columns.begin(), columns.end(), d.name) == columns.end()) columns.push_back(d.name);
        }
      }
    }
  }
}

}  // namespace

std::string yaml_quoted(const std::string& text) {
  // A YAML single-quoted string: the text may hold any character.
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("''") : std::string(1, c);
  return quoted + "'";
}

std::string recorder_override(const std::string& dir) { return "recorder.output_dir=" + yaml_quoted(dir); }

// Why a run did not succeed, from its exit status and its summary ("" when it did): a non-zero
// exit, an `outcome` other than "done" (unless the run's expect: names the outcome it must have),
// or a `fault`.
std::string run_failure(int status, const nlohmann::json* summary, bool outcome_expected) {
  std::string why;
  if (status == -1) why = "could not be started";
  else if (WIFSIGNALED(status)) why = "killed by signal " + std::to_string(WTERMSIG(status));
  else if (WEXITSTATUS(status) != 0) why = "exit " + std::to_string(WEXITSTATUS(status));
  if (summary) {
    if (!outcome_expected && summary->contains("outcome") && (*summary)["outcome"] != "done") {
      const nlohmann::json& o = (*summary)["outcome"];
      why += (why.empty() ? "" : ", ") + std::string("outcome ") + (o.is_string() ? o.get<std::string>() : o.dump());
    }
    if (summary->contains("fault")) {
      const nlohmann::json& f = (*summary)["fault"];
      if (!f.is_string() || !f.get<std::string>().empty()) {
        why += (why.empty() ? "" : ", ") + std::string("fault: ") + (f.is_string() ? f.get<std::string>() : f.dump());
      }
    }
  } else {
    why += std::string(why.empty() ? "" : ", ") + "no summary written";
  }
  return why;
}

bool Expectation::check(const nlohmann::json& summary, std::string& why) const {
  if (!summary.contains(key)) {
    why = key + ": missing from the summary";
    return false;
  }
  const nlohmann::json& got = summary[key];
  if (kind == Kind::kBool) {
    why = key + " = " + got.dump() + ", expected " + (flag ? "true" : "false");
    return got.is_boolean() && got.get<bool>() == flag;
  }
  if (kind == Kind::kWord) {
    why = key + " = " + got.dump() + ", expected " + text;
    return got.is_string() && got.get<std::string>() == text;
  }
  if (!got.is_number()) {
    why = key + " = " + got.dump() + ", expected a number " + text;
    return false;
  }
  const double v = got.get<double>();
  std::ostringstream s;
  s << key << " = " << v << ", expected ";
  bool ok = false;
  switch (kind) {
    case Kind::kRange:
      s << "in [" << a << ", " << b << "]";
      ok = v >= a && v <= b;
      break;
    case Kind::kGe:
      s << ">= " << a;
      ok = v >= a;
      break;
    case Kind::kLe:
      s << "<= " << a;
      ok = v <= a;
      break;
    default:
      s << "== " << a;
      ok = std::abs(v - a) < 1e-12;
      break;
  }
  why = s.str();
  return ok;
}

ExperimentSpec load_experiment_spec(const std::string& file, const std::vector<std::string>& sets,
                                    std::vector<std::string>& errors) {
  ExperimentSpec spec;
  {
    std::ifstream probe(file);
    if (!probe) {
      errors.push_back(file + ": error: cannot read: " + std::strerror(errno));
      return spec;
    }
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    errors.push_back(Diagnostic{SourceLocation{file, e.mark.line + 1, e.mark.column + 1}, e.msg}.str());
    return spec;
  }
  SpecReader r(file, errors);
  const std::vector<std::string> top = {"experiment", "runs", "agree", "plots", "scenes"};
  if (!root.IsMap()) {
    r.error(SourceLocation{file, 1, 1}, "expected a map with keys " + join(top));
    r.flush();
    return spec;
  }
  r.keys(root, "experiment spec", top, {"runs"});
  spec.name = fs::path(file).stem().string();
  if (root["experiment"] && r.string(root["experiment"], "experiment", spec.name)) {
    r.folder_name(root["experiment"], "experiment", spec.name);
  }

  // runs
  std::map<std::string, SourceLocation> names;
  std::vector<std::vector<SourceLocation>> set_places;
  if (const YAML::Node runs = root["runs"]) {
    if (!runs.IsSequence() || runs.size() == 0) r.error(runs, "runs: expected a list of runs (at least one)");
    for (std::size_t i = 0; runs.IsSequence() && i < runs.size(); ++i) {
      const YAML::Node n = runs[i];
      const std::string what = "runs[" + std::to_string(i) + "]";
      if (!r.keys(n, what, {"name", "label", "graph", "set", "expect", "scene"}, {"name", "graph"})) continue;
      ExperimentRun run;
      run.where = r.at(n);
      bool ok = true;
      if (n["name"] && r.string(n["name"], what + ".name", run.name) && r.folder_name(n["name"], what + ".name", run.name)) {
        if (const auto first = names.find(run.name); first != names.end()) {
          r.error(n["name"], what + ".name: run '" + run.name + "' is named twice (first at line " +
                                 std::to_string(first->second.line) + ")");
          ok = false;
        } else {
          names[run.name] = r.at(n["name"]);
        }
      } else {
        ok = false;
      }
      const std::string label = "run '" + (run.name.empty() ? what : run.name) + "'";
      run.label = run.name;
      if (n["label"]) r.string(n["label"], label + ": label", run.label);
      if (n["graph"] && r.string(n["graph"], label + ": graph", run.graph)) {
        run.graph = (fs::path(file).parent_path() / run.graph).lexically_normal().string();
        std::error_code ec;
        if (!fs::is_regular_file(run.graph, ec)) {
          r.error(n["graph"], label + ": graph " + run.graph + ": " + (fs::exists(run.graph, ec) ? "not a file" : "no such file"));
          ok = false;
        }
      } else {
        ok = false;
      }
      std::vector<SourceLocation> places;
      if (const YAML::Node s = n["set"]) {
        if (!r.strings(s, label + ": set", run.sets)) ok = false;
        for (std::size_t k = 0; s.IsSequence() && k < s.size(); ++k) places.push_back(r.at(s[k]));
      }
      if (const YAML::Node sc = n["scene"]) {
        run.scene_where = r.at(sc);
        if (r.strings(sc, label + ": scene", run.scene_params)) {
          for (std::size_t k = 0; k < run.scene_params.size(); ++k) {
            const auto& p = run.scene_params[k];
            const auto dot = p.find('.');
            if (dot == std::string::npos || dot == 0 || dot + 1 == p.size() || p.find('=') != std::string::npos) {
              r.error(sc[k], label + ": scene[" + std::to_string(k) + "]: expected NODE.PARAM or world.scene (what takes the scene file), got '" + p + "'");
            }
          }
        }
      }
      if (const YAML::Node e = n["expect"]) {
        if (!e.IsMap()) {
          r.error(e, label + ": expect: expected a map of summary keys to expected values");
        } else {
          for (auto it = e.begin(); it != e.end(); ++it) {
            Expectation x;
            if (r.expectation(it->first, it->second, label + ": expect", x)) run.expect.push_back(x);
          }
        }
      }
      if (!ok && run.name.empty()) continue;
      spec.runs.push_back(run);
      set_places.push_back(places.size() == run.sets.size() ? places : std::vector<SourceLocation>(run.sets.size(), run.where));
    }
  }

  auto known_runs = [&](const YAML::Node& list, const std::string& what, std::vector<std::string>& out) {
    if (!r.strings(list, what, out)) return;
    for (std::size_t k = 0; k < out.size(); ++k) {
      if (!names.count(out[k])) {
        std::vector<std::string> all;
        for (const auto& [name, where] : names) all.push_back(name);
        r.error(list[k], what + ": unknown run '" + out[k] + "' (runs: " + join(all) + ")");
      }
    }
  };

  // scenes
  if (const YAML::Node study = root["scenes"]) {
    read_study(r, study, file, spec.study);
    auto named_run = [&](const char* key, const std::string& name) {
      if (!study.IsMap() || !study[key] || name.empty() || names.count(name)) return;
      std::vector<std::string> all;
      for (const auto& [n, where] : names) all.push_back(n);
      r.error(study[key], std::string("scenes.") + key + ": unknown run '" + name + "' (runs: " + join(all) + ")");
    };
    named_run("reference", spec.study.reference);
    named_run("classify", spec.study.classify);
    for (const ExperimentRun& run : spec.runs) {
      if (run.scene_params.empty())
        r.error(run.where, "run '" + run.name + "': a study's run needs scene: [NODE.PARAM, ...], the parameters that take the scene file");
    }
    if (!spec.agree.empty() || root["agree"]) r.error(root["agree"], "agree: not in a study (compare the runs' rates in the study's summary)");
  } else {
    for (const ExperimentRun& run : spec.runs) {
      if (!run.scene_params.empty()) r.error(run.scene_where, "run '" + run.name + "': scene: only in a study (a spec with scenes:)");
    }
  }

  // agree
  if (const YAML::Node agree = root["agree"]) {
    if (!agree.IsSequence()) r.error(agree, "agree: expected a list of {runs, key, within}");
    for (std::size_t i = 0; agree.IsSequence() && i < agree.size(); ++i) {
      const YAML::Node n = agree[i];
      const std::string what = "agree[" + std::to_string(i) + "]";
      if (!r.keys(n, what, {"runs", "key", "within"}, {"runs", "key", "within"})) continue;
      Agreement a;
      if (n["runs"]) known_runs(n["runs"], what + ".runs", a.runs);
      if (n["runs"] && n["runs"].IsSequence() && n["runs"].size() < 2) r.error(n["runs"], what + ".runs: name two runs or more");
      if (n["key"]) r.string(n["key"], what + ".key", a.key);
      if (n["within"] && r.number(n["within"], what + ".within", a.within) && a.within < 0) {
        r.error(n["within"], what + ".within: must not be negative");
      }
      spec.agree.push_back(a);
    }
  }

  // plots
  std::vector<std::vector<SourceLocation>> plot_run_places;
  std::set<std::string> plot_files;
  if (const YAML::Node plots = root["plots"]) {
    if (!plots.IsSequence()) r.error(plots, "plots: expected a list of plots");
    for (std::size_t i = 0; plots.IsSequence() && i < plots.size(); ++i) {
      const YAML::Node n = plots[i];
      const std::string what = "plots[" + std::to_string(i) + "]";
      if (!r.keys(n, what, {"file", "title", "input", "column", "scale", "ylabel", "lines", "runs"},
                  {"file", "input", "column"})) {
        continue;
      }
      Plot p;
      p.where = r.at(n);
      if (n["file"] && r.string(n["file"], what + ".file", p.file)) {
        if (r.folder_name(n["file"], what + ".file", p.file) && !plot_files.insert(p.file).second) {
          r.error(n["file"], what + ".file: '" + p.file + "' is drawn twice");
        }
      }
      if (n["title"]) r.string(n["title"], what + ".title", p.title);
      if (n["input"]) r.string(n["input"], what + ".input", p.input);
      if (n["column"]) r.string(n["column"], what + ".column", p.column);
      p.input_where = n["input"] ? r.at(n["input"]) : p.where;
      p.column_where = n["column"] ? r.at(n["column"]) : p.where;
      if (n["ylabel"]) r.string(n["ylabel"], what + ".ylabel", p.ylabel);
      if (n["scale"]) r.number(n["scale"], what + ".scale", p.scale);
      if (const YAML::Node lines = n["lines"]) {
        if (!lines.IsMap()) r.error(lines, what + ".lines: expected a map of label: value");
        for (auto it = lines.begin(); lines.IsMap() && it != lines.end(); ++it) {
          std::string label;
          double v = 0;
          if (r.string(it->first, what + ".lines", label) && r.number(it->second, what + ".lines." + label, v)) {
            p.lines.push_back({label, v});
          }
        }
      }
      std::vector<SourceLocation> places;
      if (n["runs"]) {
        if (n["runs"].IsSequence() && n["runs"].size() == 0) r.error(n["runs"], what + ".runs: name one run or more");
        known_runs(n["runs"], what + ".runs", p.runs);
        for (std::size_t k = 0; n["runs"].IsSequence() && k < n["runs"].size(); ++k) places.push_back(r.at(n["runs"][k]));
      }
      spec.plots.push_back(p);
      plot_run_places.push_back(places);
    }
  }

  // Every run's graph as it will run: loaded, overridden, validated; nothing has started yet.
  std::vector<std::string> graph_errors;
  PluginRegistry plugins;
  for (std::size_t i = 0; i < spec.runs.size(); ++i) {
    ExperimentRun& run = spec.runs[i];
    std::error_code ec;
    if (run.graph.empty() || !fs::is_regular_file(run.graph, ec)) continue;
    check_graph(run, set_places[i], sets, spec.study.base_scene, plugins, graph_errors);
  }

  if (spec.study.present) {
    if (root["plots"]) r.error(root["plots"], "plots: not in a study (it draws its own: docs/BENCHMARK.md, \"Plots\")");
    for (const ExperimentRun& run : spec.runs) {
      if (run.name != spec.study.reference || !run.validated || run.recorded.count("joint_state")) continue;
      r.error(run.where, "run '" + run.name + "': the study's reference run must record joint_state (a node 'recorder' with input joint_state connected): its path places the obstacles");
    }
  }

  // Plots against what the runs record: the input must be recorded, the column must be in it.
  for (std::size_t i = 0; i < spec.plots.size(); ++i) {
    const Plot& p = spec.plots[i];
    if (p.input.empty() || p.column.empty()) continue;
    const std::string what = "plots[" + std::to_string(i) + "] (" + p.file + ")";
    bool any = false;
    for (const ExperimentRun& run : spec.runs) {
      const auto listed = std::find(p.runs.begin(), p.runs.end(), run.name);
      if (!p.runs.empty() && listed == p.runs.end()) continue;
      const auto rec = run.recorded.find(p.input);
      if (rec == run.recorded.end()) {
        // A listed run must record it; without `runs:` the runs that record it are drawn.
        if (!p.runs.empty() && run.validated) {
          std::vector<std::string> inputs;
          for (const auto& [in, cols] : run.recorded) inputs.push_back(in);
          const SourceLocation where = plot_run_places[i].size() == p.runs.size()
                                           ? plot_run_places[i][static_cast<std::size_t>(listed - p.runs.begin())]
                                           : p.where;
          r.error(where, what + ": run '" + run.name + "' records no input '" + p.input + "'" +
                             (run.has_recorder ? " (its recorder records: " + join(inputs) + ")"
                                               : " (its graph has no node 'recorder' of plugin recorder)"));
        }
        continue;
      }
      any = true;
      const auto& cols = rec->second;
      if (!cols.empty() && std::find(cols.begin(), cols.end(), p.column) == cols.end()) {
        r.error(p.column_where, what + ": input '" + p.input + "' has no column '" + p.column + "' (columns: " + join(cols) + ")");
        break;
      }
    }
    bool all_validated = true;
    for (const ExperimentRun& run : spec.runs) all_validated = all_validated && run.validated;
    if (!any && p.runs.empty() && all_validated) r.error(p.input_where, what + ": no run records input '" + p.input + "'");
  }
  r.flush();
  errors.insert(errors.end(), graph_errors.begin(), graph_errors.end());
  return spec;
}

}  // namespace selfmotion::cli
