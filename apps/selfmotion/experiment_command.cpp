// selfmotion experiment SPEC: runs a set of graph runs (e.g. the paper's baseline and its three
// (M_N, D_N) sets), collects their summaries, checks the expectations the spec states, and plots
// recorded signals of all runs overlaid (gnuplot, PNG).
//
// The spec (YAML):
//   experiment: NAME
//   runs:
//     - {name: baseline, label: "...", graph: solar_panel_baseline.yaml, set: [node.param=v, ...],
//        expect: {collided: true, min_distance_m: ">= 0.045"}}
//   agree:
//     - {runs: [set1, set2, set3], key: final_distance_m, within: 0.001}
//   plots:
//     - {file: distance.png, title: "...", input: truth, column: min_distance, scale: 1000,
//        ylabel: "...", lines: {d_safe: 50}, runs: [names...]}
// Paths are relative to the spec file. Every run records into OUT/<run>/ (recorder node
// `recorder`'s output_dir is set for it) and writes OUT/<run>/summary.json. Run i (from 1) uses
// DDS domain $SELFMOTION_DOMAIN + i, so runs never see each other's topics.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"

namespace selfmotion::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kUsage = R"(usage: selfmotion experiment SPEC [--out DIR] [--only RUN]... [--set NODE.PARAM=V]...

Runs every run of the experiment SPEC one after the other (each a `selfmotion run` of its
graph with its overrides), writes OUT/summary.json (all runs) and OUT/<run>/summary.json, the
recordings under OUT/<run>/, and the spec's plots as PNG into OUT. Checks each run's `expect:`
entries and exits 1 when one fails.
  --out DIR     output folder (default: results/<experiment name>)
  --only RUN    run only these runs (repeatable); plots show the runs that exist in OUT
  --set ...     an override applied to every run (after the run's own)
)";

struct Run {
  std::string name, label, graph;
  std::vector<std::string> sets;
  YAML::Node expect;
};

std::string self_exe() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("selfmotion") : p.string();
}

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// "expect" entries: true/false, ">= 0.045", "<= 0.001", "== 3", or "0.040 .. 0.044" (inclusive).
bool check(const json& summary, const std::string& key, const YAML::Node& want, std::string& why) {
  if (!summary.contains(key)) {
    why = key + ": missing from the summary";
    return false;
  }
  const json& got = summary[key];
  const std::string text = want.Scalar();
  if (got.is_string()) {  // a word, e.g. outcome: done
    why = key + " = " + got.dump() + ", expected " + text;
    return got.get<std::string>() == text;
  }
  if (text == "true" || text == "false") {
    const bool ok = got.is_boolean() && got.get<bool>() == (text == "true");
    why = key + " = " + got.dump() + ", expected " + text;
    return ok;
  }
  if (const auto dots = text.find(".."); dots != std::string::npos && text.find('.', dots + 2) != dots + 2) {
    const double lo = std::stod(text.substr(0, dots));
    const double hi = std::stod(text.substr(dots + 2));
    if (!got.is_number()) {
      why = key + " = " + got.dump() + ", expected a number in " + text;
      return false;
    }
    const double v = got.get<double>();
    std::ostringstream s;
    s << key << " = " << v << ", expected in [" << lo << ", " << hi << "]";
    why = s.str();
    return v >= lo && v <= hi;
  }
  std::string op = "==";
  std::string number = text;
  for (const char* candidate : {">=", "<=", "=="}) {
    if (text.rfind(candidate, 0) == 0) {
      op = candidate;
      number = text.substr(2);
    }
  }
  const double limit = std::stod(number);
  if (!got.is_number()) {
    why = key + " = " + got.dump() + ", expected a number " + text;
    return false;
  }
  const double v = got.get<double>();
  const bool ok = op == ">=" ? v >= limit : op == "<=" ? v <= limit : std::abs(v - limit) < 1e-12;
  std::ostringstream s;
  s << key << " = " << v << ", expected " << op << " " << limit;
  why = s.str();
  return ok;
}

int column_of(const fs::path& csv, const std::string& column) {
  std::ifstream f(csv);
  std::string header;
  std::getline(f, header);
  std::istringstream cols(header);
  std::string c;
  for (int i = 1; std::getline(cols, c, ','); ++i) {
    if (c == column) return i;
  }
  return -1;
}

long long first_time(const fs::path& csv) {
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  if (!std::getline(f, line)) return 0;
  return std::stoll(line.substr(0, line.find(',')));
}

// A gnuplot string literal.
std::string gp_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// One PNG with every run's series overlaid.
bool plot(const YAML::Node& p, const std::vector<Run>& runs, const fs::path& out, std::string& error) {
  const std::string file = p["file"].as<std::string>();
  const std::string input = p["input"].as<std::string>();
  const std::string column = p["column"].as<std::string>();
  const double scale = p["scale"] ? p["scale"].as<double>() : 1.0;
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1000,600 font 'sans,11'\nset output " << gp_string((out / file).string()) << "\n"
     << "set termoption noenhanced\nset datafile separator ','\nset grid\nset key top right opaque box\nset xlabel 'time [s]'\n"
     << "set title " << gp_string(p["title"] ? p["title"].as<std::string>() : column) << "\n"
     << "set ylabel " << gp_string(p["ylabel"] ? p["ylabel"].as<std::string>() : column) << "\n";
  std::vector<std::string> series;
  for (const auto& r : runs) {
    if (p["runs"]) {
      bool listed = false;
      for (const auto& n : p["runs"]) listed = listed || n.as<std::string>() == r.name;
      if (!listed) continue;
    }
    const fs::path csv = out / r.name / (input + ".csv");
    if (!fs::exists(csv)) continue;
    const int col = column_of(csv, column);
    if (col < 0) {
      error = csv.string() + " has no column '" + column + "'";
      return false;
    }
    const long long t0 = first_time(csv);
    std::ostringstream s;
    s << gp_string(csv.string()) << " every ::1 using (($1-" << t0 << ")*1e-9):($" << col << "*" << scale
      << ") with lines lw 2 title " << gp_string(r.label.empty() ? r.name : r.label);
    series.push_back(s.str());
  }
  if (p["lines"]) {
    for (auto it = p["lines"].begin(); it != p["lines"].end(); ++it) {
      std::ostringstream s;
      s << it->second.as<double>() << " with lines dt 2 lc rgb 'gray40' title " << gp_string(it->first.as<std::string>());
      series.push_back(s.str());
    }
  }
  if (series.empty()) {
    error = "no recorded '" + input + "' for any run";
    return false;
  }
  gp << "plot ";
  for (std::size_t i = 0; i < series.size(); ++i) gp << (i ? ", \\\n     " : "") << series[i];
  gp << "\n";
  const fs::path script = out / (fs::path(file).stem().string() + ".gp");
  std::ofstream(script) << gp.str();
  if (std::system(("gnuplot " + quote(script.string()) + " 2>&1").c_str()) != 0) {
    error = "gnuplot failed on " + script.string();
    return false;
  }
  return true;
}

}  // namespace

int experiment_command(int argc, char** argv) {
  Args args(argc, argv, {"--out", "--only", "--set"}, {});
  if (args.help()) return std::fputs(kUsage, stdout), 0;
  if (!args.error().empty()) return usage_error("experiment", args.error(), kUsage);
  if (args.positional().size() != 1) return usage_error("experiment", "expected one SPEC file", kUsage);
  const fs::path spec_path = args.positional()[0];
  YAML::Node spec;
  try {
    spec = YAML::LoadFile(spec_path.string());
  } catch (const YAML::Exception& e) {
    std::fprintf(stderr, "%s:%d:%d: error: %s\n", spec_path.c_str(), e.mark.line + 1, e.mark.column + 1, e.msg.c_str());
    return 2;
  }
  const std::string name = spec["experiment"] ? spec["experiment"].as<std::string>() : spec_path.stem().string();
  const fs::path out = args.value("--out").value_or("results/" + name);
  const auto only = args.values("--only");
  std::vector<Run> runs;
  for (const auto& r : spec["runs"]) {
    Run run;
    run.name = r["name"].as<std::string>();
    run.label = r["label"] ? r["label"].as<std::string>() : run.name;
    run.graph = (spec_path.parent_path() / r["graph"].as<std::string>()).lexically_normal().string();
    if (r["set"]) {
      for (const auto& s : r["set"]) run.sets.push_back(s.as<std::string>());
    }
    run.expect = r["expect"];
    runs.push_back(run);
  }
  if (runs.empty()) {
    std::fprintf(stderr, "%s: error: the experiment lists no runs\n", spec_path.c_str());
    return 2;
  }
  fs::create_directories(out);

  json all = json::object();
  int failures = 0;
  int index = 0;
  const char* domain_env = std::getenv("SELFMOTION_DOMAIN");
  const int domain_base = domain_env ? std::atoi(domain_env) : 0;
  for (const auto& r : runs) {
    ++index;
    const bool selected = only.empty() || std::find(only.begin(), only.end(), r.name) != only.end();
    const fs::path dir = out / r.name;
    if (selected) {
      fs::create_directories(dir);
      std::printf("== run %d/%zu: %s (%s)\n", index, runs.size(), r.name.c_str(), r.label.c_str());
      std::fflush(stdout);
      std::string cmd = "SELFMOTION_DOMAIN=" + std::to_string(domain_base + index) + " " + quote(self_exe()) + " run " +
                        quote(r.graph) + " --summary " + quote((dir / "summary.json").string()) + " --set " +
                        quote("recorder.output_dir=" + dir.string());
      for (const auto& s : r.sets) cmd += " --set " + quote(s);
      for (const auto& s : args.values("--set")) cmd += " --set " + quote(s);
      const int rc = std::system(cmd.c_str());
      if (rc != 0) {
        std::printf("   run '%s' failed (exit %d)\n", r.name.c_str(), WEXITSTATUS(rc));
        ++failures;
        continue;
      }
    }
    if (!fs::exists(dir / "summary.json")) continue;
    json summary;
    std::ifstream(dir / "summary.json") >> summary;
    summary["label"] = r.label;
    if (r.expect && selected) {
      json checks = json::array();
      for (auto it = r.expect.begin(); it != r.expect.end(); ++it) {
        std::string why;
        const bool ok = check(summary, it->first.as<std::string>(), it->second, why);
        checks.push_back({{"check", why}, {"ok", ok}});
        if (!ok) {
          ++failures;
          std::printf("   FAILED %s: %s\n", r.name.c_str(), why.c_str());
        }
      }
      summary["expectations"] = checks;
    }
    summary.erase("nodes");
    all[r.name] = summary;
  }

  std::printf("\n%-18s %8s %10s %10s %11s %9s %8s %7s\n", "run", "collided", "d_min[mm]", "e_max[mm]", "e_final[mm]",
              "psi[deg]", "f[N]", "misses");
  for (const auto& r : runs) {
    if (!all.contains(r.name)) continue;
    const json& s = all[r.name];
    auto num = [&](const char* k, double scale) { return s.contains(k) && s[k].is_number() ? s[k].get<double>() * scale : NAN; };
    std::printf("%-18s %8s %10.1f %10.3f %11.4f %9.1f %8.1f %7.0f\n", r.name.c_str(),
                s.contains("collided") ? (s["collided"].get<bool>() ? "yes" : "no") : "-", num("min_distance_m", 1e3),
                num("max_ee_error_m", 1e3), num("final_ee_error_m", 1e3), num("arm_angle_change_deg", 1),
                num("final_repulsion_N", 1), num("deadline_misses", 1));
  }
  // Runs that must reach the same figure, e.g. the same steady state.
  json agreements = json::array();
  for (const auto& a : spec["agree"]) {
    const std::string key = a["key"].as<std::string>();
    const double within = a["within"].as<double>();
    double lo = INFINITY, hi = -INFINITY;
    std::string names;
    for (const auto& n : a["runs"]) {
      const std::string run = n.as<std::string>();
      names += (names.empty() ? "" : ", ") + run;
      if (!all.contains(run) || !all[run].contains(key) || !all[run][key].is_number()) {
        lo = INFINITY;
        hi = INFINITY;
        break;
      }
      lo = std::min(lo, all[run][key].get<double>());
      hi = std::max(hi, all[run][key].get<double>());
    }
    const bool ok = std::isfinite(hi - lo) && hi - lo <= within;
    std::printf("agree %-22s over [%s]: spread %.4g (within %.4g): %s\n", key.c_str(), names.c_str(), hi - lo, within,
                ok ? "ok" : "FAILED");
    if (!ok) ++failures;
    agreements.push_back({{"key", key}, {"runs", names}, {"spread", hi - lo}, {"within", within}, {"ok", ok}});
  }
  std::ofstream(out / "summary.json") << json{{"experiment", name}, {"runs", all}, {"agreements", agreements}}.dump(2)
                                      << "\n";

  for (const auto& p : spec["plots"]) {
    std::string error;
    if (!plot(p, runs, out, error)) {
      std::printf("plot %s: %s\n", p["file"].as<std::string>().c_str(), error.c_str());
      ++failures;
    } else {
      std::printf("plot: %s\n", (out / p["file"].as<std::string>()).c_str());
    }
  }
  std::printf("summary: %s\n%s\n", (out / "summary.json").c_str(), failures ? "experiment: FAILED" : "experiment: ok");
  return failures ? 1 : 0;
}

}  // namespace selfmotion::cli
