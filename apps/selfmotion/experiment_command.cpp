// selfmotion experiment SPEC: runs a set of graph runs (e.g. the paper's baseline and its three
// (M_N, D_N) sets), collects their summaries, checks the expectations the spec states, and plots
// recorded signals of all runs overlaid (gnuplot, PNG).
//
// The spec's schema, its errors and the checks made before the first run: docs/EXPERIMENT.md
// ("The spec") and experiment_spec.cpp. Every run records into OUT/<run>/ (the `recorder`
// node's output_dir is set for it) and writes OUT/<run>/summary.json. Run i (from 1) uses DDS
// domain $SELFMOTION_DOMAIN + i, so runs never see each other's topics.
#include <sys/wait.h>

#include <algorithm>
#include <optional>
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
#include "experiment_spec.hpp"
#include "gnuplot.hpp"
#include "study.hpp"

namespace selfmotion::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kUsage = R"(usage: selfmotion experiment SPEC [--out DIR] [--only RUN]... [--jobs N] [--scenes-only] [--set NODE.PARAM=V]...

Runs every run of the experiment SPEC one after the other (each a `selfmotion run` of its
graph with its overrides), writes OUT/summary.json (all runs) and OUT/<run>/summary.json, the
recordings under OUT/<run>/, and the spec's plots as PNG into OUT. Checks each run's `expect:`
entries. Before the first run, the spec is checked against its schema and every run's graph is
loaded and validated with its overrides; every problem is printed as FILE:LINE:COL: error: ...
and the command exits 2. It exits 1 when a run fails (exit code, outcome, fault), an
expectation, an agreement or a plot fails.
  --out DIR     output folder (default: results/<experiment name>)
  --only RUN    run only these runs (repeatable); plots show the runs that exist in OUT
  --set ...     an override applied to every run (after the run's own)
  --jobs N      a study (a spec with scenes:, docs/BENCHMARK.md): N runs side by side, run k of
                them in DDS domain $SELFMOTION_DOMAIN + 1 + k with every *_port parameter + 100 k
  --scenes-only a study: run the reference run, draw the scenes into OUT/scenes/ and stop
)";

std::string self_exe() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("selfmotion") : p.string();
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
  return std::strtoll(line.substr(0, line.find(',')).c_str(), nullptr, 10);
}

// One PNG with every run's series overlaid.
bool plot(const Plot& p, const std::vector<ExperimentRun>& runs, const fs::path& out, std::string& error) {
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1000,600 font 'sans,11'\nset output " << gp_string((out / p.file).string()) << "\n"
     << "set termoption noenhanced\nset datafile separator ','\nset grid\nset key below box\nset xlabel 'time [s]'\n"
     << "set title " << gp_string(p.title.empty() ? p.column : p.title) << "\n"
     << "set ylabel " << gp_string(p.ylabel.empty() ? p.column : p.ylabel) << "\n";
  std::vector<std::string> series;
  for (const auto& r : runs) {
    if (!p.runs.empty() && std::find(p.runs.begin(), p.runs.end(), r.name) == p.runs.end()) continue;
    const fs::path csv = out / r.name / (p.input + ".csv");
    if (std::error_code ec; !fs::exists(csv, ec)) continue;
    // The columns were checked before the runs where the message type's CSV layout is known;
    // this is the check for the others.
    const int col = column_of(csv, p.column);
    if (col < 0) {
      error = csv.string() + " has no column '" + p.column + "'";
      return false;
    }
    const long long t0 = first_time(csv);
    std::ostringstream s;
    s << gp_string(csv.string()) << " every ::1 using (($1-" << t0 << ")*1e-9):($" << col << "*" << p.scale
      << ") with lines lw 2 title " << gp_string(r.label.empty() ? r.name : r.label);
    series.push_back(s.str());
  }
  for (const auto& [label, value] : p.lines) {
    std::ostringstream s;
    s << value << " with lines dt 2 lc rgb 'gray40' title " << gp_string(label);
    series.push_back(s.str());
  }
  if (series.size() == p.lines.size()) {
    error = "no recorded '" + p.input + "' for any run";
    return false;
  }
  gp << "plot ";
  for (std::size_t i = 0; i < series.size(); ++i) gp << (i ? ", \\\n     " : "") << series[i];
  gp << "\n";
  return run_gnuplot(out, p.file, gp.str(), error);
}

}  // namespace

int experiment_command(int argc, char** argv) {
  Args args(argc, argv, {"--out", "--only", "--set", "--jobs"}, {"--scenes-only"});
  if (args.help()) return std::fputs(kUsage, stdout), 0;
  if (!args.error().empty()) return usage_error("experiment", args.error(), kUsage);
  if (args.positional().size() != 1) return usage_error("experiment", "expected one SPEC file", kUsage);
  const fs::path spec_path = args.positional()[0];

  // Everything that can be wrong with the input is found here, before the first run starts.
  std::vector<std::string> errors;
  const ExperimentSpec spec = load_experiment_spec(spec_path.string(), args.values("--set"), errors);
  const auto only = args.values("--only");
  for (const auto& o : only) {
    bool known = false;
    for (const auto& r : spec.runs) known = known || r.name == o;
    if (!known && !spec.runs.empty()) {
      std::string names;
      for (const auto& r : spec.runs) names += (names.empty() ? "" : ", ") + r.name;
      errors.push_back("--only " + o + ": error: no such run (runs: " + names + ")");
    }
  }
  if (!errors.empty()) {
    for (const auto& e : errors) std::fprintf(stderr, "%s\n", e.c_str());
    std::fprintf(stderr, "%zu error%s in %s\n", errors.size(), errors.size() == 1 ? "" : "s", spec_path.c_str());
    return 2;
  }
  std::optional<std::uint32_t> env;
  std::string error;
  if (!env_domain(env, error)) return usage_error("experiment", error, kUsage);
  const std::uint32_t domain_base = env.value_or(0);
  long jobs = 1;
  if (const auto j = args.value("--jobs")) {
    if (!parse_count("--jobs", *j, jobs, error)) return usage_error("experiment", error, kUsage);
    if (!spec.study.present && jobs > 1)
      return usage_error("experiment", "--jobs: only for a study (a spec with scenes:); a spec's runs go one after another", kUsage);
  }
  if (!spec.study.present && args.has("--scenes-only"))
    return usage_error("experiment", "--scenes-only: only for a study (a spec with scenes:)", kUsage);
  if (spec.study.present) {
    if (!only.empty()) return usage_error("experiment", "--only: not for a study (every run goes on every scene)", kUsage);
    if (domain_base + static_cast<std::uint64_t>(jobs) > kMaxDomain)
      return usage_error("experiment", "slot k of --jobs takes DDS domain $SELFMOTION_DOMAIN + 1 + k: " + std::to_string(domain_base) +
                                           " + " + std::to_string(jobs) + " passes the last domain, " + std::to_string(kMaxDomain), kUsage);
    for (const auto& r : spec.runs) {
      for (const auto& [param, port] : r.ports) {
        if (port + 100LL * (jobs - 1) > 65535)
          return usage_error("experiment", "--jobs " + std::to_string(jobs) + ": run '" + r.name + "' " + param + " = " +
                                               std::to_string(port) + " shifted by 100 per slot passes 65535", kUsage);
      }
    }
    const fs::path study_out = args.value("--out").value_or("results/" + spec.name);
    if (const std::string why = output_dir_problem(study_out.string()); !why.empty()) {
      std::fprintf(stderr, "selfmotion experiment: %s %s: %s\n", args.has("--out") ? "--out" : "output folder",
                   study_out.c_str(), why.c_str());
      return 2;
    }
    StudyOptions options;
    options.out = study_out;
    options.jobs = static_cast<int>(jobs);
    options.domain_base = domain_base;
    options.self = self_exe();
    options.sets = args.values("--set");
    options.scenes_only = args.has("--scenes-only");
    return run_study(spec, options);
  }
  if (domain_base + spec.runs.size() > kMaxDomain) {
    return usage_error("experiment",
                       "run i takes DDS domain $SELFMOTION_DOMAIN + i: " + std::to_string(domain_base) + " + " +
                           std::to_string(spec.runs.size()) + " runs passes the last domain, " + std::to_string(kMaxDomain),
                       kUsage);
  }
  const fs::path out = args.value("--out").value_or("results/" + spec.name);
  if (const std::string why = output_dir_problem(out.string()); !why.empty()) {
    std::fprintf(stderr, "selfmotion experiment: %s %s: %s\n", args.has("--out") ? "--out" : "output folder",
                 out.c_str(), why.c_str());
    return 2;
  }

  json all = json::object();
  int failures = 0;
  int index = 0;
  const auto& runs = spec.runs;
  for (const auto& r : runs) {
    ++index;
    const bool selected = only.empty() || std::find(only.begin(), only.end(), r.name) != only.end();
    const fs::path dir = out / r.name;
    std::error_code ec;
    const fs::path summary_file = dir / "summary.json";
    int status = 0;
    if (selected) {
      fs::create_directories(dir, ec);
      if (ec) {
        std::printf("   run '%s' FAILED: cannot create %s: %s\n", r.name.c_str(), dir.c_str(), ec.message().c_str());
        ++failures;
        continue;
      }
      // A summary left from an earlier run must not stand in for this one.
      fs::remove(summary_file, ec);
      std::printf("== run %d/%zu: %s (%s)\n", index, runs.size(), r.name.c_str(), r.label.c_str());
      std::fflush(stdout);
      std::string cmd = "SELFMOTION_DOMAIN=" + std::to_string(domain_base + static_cast<std::uint32_t>(index)) + " " +
                        shell_quote(self_exe()) + " run " + shell_quote(r.graph) + " --summary " + shell_quote(summary_file.string());
      if (r.has_recorder) cmd += " --set " + shell_quote(recorder_override(dir.string()));
      for (const auto& s : r.sets) cmd += " --set " + shell_quote(s);
      for (const auto& s : args.values("--set")) cmd += " --set " + shell_quote(s);
      status = std::system(cmd.c_str());
    }
    if (!fs::exists(summary_file, ec)) {
      if (selected) {
        std::printf("   run '%s' FAILED: %s\n", r.name.c_str(), run_failure(status, nullptr).c_str());
        ++failures;
      }
      continue;
    }
    json summary;
    try {
      std::ifstream(summary_file) >> summary;
    } catch (const std::exception& e) {
      std::printf("   run '%s' FAILED: %s is not JSON: %s\n", r.name.c_str(), summary_file.c_str(), e.what());
      if (selected) ++failures;
      continue;
    }
    summary["label"] = r.label;
    if (selected) {
      const bool outcome_expected =
          std::any_of(r.expect.begin(), r.expect.end(), [](const Expectation& e) { return e.key == "outcome"; });
      const std::string why = run_failure(status, &summary, outcome_expected);
      summary["ok"] = why.empty();
      if (!why.empty()) {
        // A run that did not succeed is not judged on its figures: it failed.
        summary["failure"] = why;
        std::printf("   run '%s' FAILED: %s\n", r.name.c_str(), why.c_str());
        ++failures;
      } else if (!r.expect.empty()) {
        json checks = json::array();
        for (const auto& e : r.expect) {
          std::string check_why;
          const bool ok = e.check(summary, check_why);
          checks.push_back({{"check", check_why}, {"ok", ok}});
          if (!ok) {
            ++failures;
            std::printf("   FAILED %s: %s\n", r.name.c_str(), check_why.c_str());
          }
        }
        summary["expectations"] = checks;
      }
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
                s.contains("collided") && s["collided"].is_boolean() ? (s["collided"].get<bool>() ? "yes" : "no") : "-",
                num("min_distance_m", 1e3), num("max_ee_error_m", 1e3), num("final_ee_error_m", 1e3),
                num("arm_angle_change_deg", 1), num("final_repulsion_N", 1), num("deadline_misses", 1));
  }
  // Runs that must reach the same figure, e.g. the same steady state.
  json agreements = json::array();
  for (const auto& a : spec.agree) {
    double lo = INFINITY, hi = -INFINITY;
    std::string names;
    for (const auto& run : a.runs) {
      names += (names.empty() ? "" : ", ") + run;
      if (!all.contains(run) || !all[run].contains(a.key) || !all[run][a.key].is_number()) {
        lo = INFINITY;
        hi = INFINITY;
        break;
      }
      lo = std::min(lo, all[run][a.key].get<double>());
      hi = std::max(hi, all[run][a.key].get<double>());
    }
    const bool ok = std::isfinite(hi - lo) && hi - lo <= a.within;
    std::printf("agree %-22s over [%s]: spread %.4g (within %.4g): %s\n", a.key.c_str(), names.c_str(), hi - lo,
                a.within, ok ? "ok" : "FAILED");
    if (!ok) ++failures;
    agreements.push_back({{"key", a.key}, {"runs", names}, {"spread", hi - lo}, {"within", a.within}, {"ok", ok}});
  }
  {
    std::ofstream f(out / "summary.json");
    f << json{{"experiment", spec.name}, {"runs", all}, {"agreements", agreements}}.dump(2) << "\n";
    f.close();
    if (!f) {
      std::fprintf(stderr, "selfmotion experiment: writing %s failed\n", (out / "summary.json").c_str());
      ++failures;
    }
  }

  for (const auto& p : spec.plots) {
    std::string plot_error;
    if (!plot(p, runs, out, plot_error)) {
      std::printf("plot %s: FAILED: %s\n", p.file.c_str(), plot_error.c_str());
      ++failures;
    } else {
      std::printf("plot: %s\n", (out / p.file).c_str());
    }
  }
  std::printf("summary: %s\n%s\n", (out / "summary.json").c_str(), failures ? "experiment: FAILED" : "experiment: ok");
  return failures ? 1 : 0;
}

}  // namespace selfmotion::cli
