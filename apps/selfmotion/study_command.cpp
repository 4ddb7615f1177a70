// `selfmotion experiment` on a spec with `scenes:`: a study of every run on many drawn scenes
// (docs/BENCHMARK.md). The reference run goes first, on the base scene; its elbow path places
// the obstacles. Then the classifying run (the baseline) on every valid scene, then the other
// runs, each run a `selfmotion run` of its own in OUT/<scene>/<run>/ (summary.json, log.txt,
// recordings), up to --jobs at a time. Writes OUT/scenes.csv (a row per scene), OUT/summary.json
// (rates and failure categories per run) and the plots.
#include "study.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "gnuplot.hpp"
#include "scene_study.hpp"

namespace selfmotion::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string fmt(double v, int digits = 4) {
  if (!std::isfinite(v)) return "";
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

std::string minutes(double s) {
  char b[32];
  const long t = std::lround(std::max(0.0, s));
  std::snprintf(b, sizeof b, "%ld:%02ld", t / 60, t % 60);
  return b;
}

// One `selfmotion run` of one run on one scene.
struct Job {
  std::size_t scene = 0;  // index into the drawn scenes (SIZE_MAX: the base scene)
  std::size_t run = 0;    // index into spec.runs
  fs::path dir, scene_file;
  int status = -1;
  bool has_summary = false;
  json summary;
};

class Pool {
 public:
  Pool(const ExperimentSpec& spec, const StudyOptions& options) : spec_(spec), options_(options) {}

  // Runs every job, up to options.jobs at a time; `label` names the phase in the progress line.
  void run(std::vector<Job*>& jobs, const std::string& label) {
    const auto start = Clock::now();
    std::map<pid_t, std::pair<Job*, int>> running;  // pid -> job, slot
    std::vector<bool> busy(static_cast<std::size_t>(options_.jobs), false);
    std::size_t next = 0, done = 0, not_ok = 0;
    auto last_print = start;
    const bool tty = ::isatty(STDOUT_FILENO) != 0;
    while (done < jobs.size()) {
      while (next < jobs.size() && running.size() < static_cast<std::size_t>(options_.jobs)) {
        const int slot = static_cast<int>(std::find(busy.begin(), busy.end(), false) - busy.begin());
        Job* job = jobs[next++];
        const pid_t pid = launch(*job, slot);
        if (pid < 0) {
          job->status = -1;
          ++done;
          ++not_ok;
          continue;
        }
        busy[static_cast<std::size_t>(slot)] = true;
        running[pid] = {job, slot};
      }
      if (running.empty()) continue;
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, 0);
      if (pid < 0) {
        if (errno == EINTR) continue;
        break;
      }
      const auto it = running.find(pid);
      if (it == running.end()) continue;
      Job* job = it->second.first;
      busy[static_cast<std::size_t>(it->second.second)] = false;
      running.erase(it);
      job->status = status;
      collect(*job);
      ++done;
      if (!ok(*job)) ++not_ok;
      const auto now = Clock::now();
      const double elapsed = std::chrono::duration<double>(now - start).count();
      const double left = elapsed / static_cast<double>(done) * static_cast<double>(jobs.size() - done);
      const bool print = tty || done == jobs.size() || now - last_print > std::chrono::seconds(15);
      if (print) {
        std::printf("%s%s: %zu/%zu runs done, %zu not successful, %s elapsed, about %s left%s", tty ? "\r" : "",
                    label.c_str(), done, jobs.size(), not_ok, minutes(elapsed).c_str(), minutes(left).c_str(),
                    tty && done < jobs.size() ? "   " : "\n");
        std::fflush(stdout);
        last_print = now;
      }
    }
  }

  // What judge_run says of a finished job ("" when it succeeded); the classifying run is judged
  // only for whether it ran (its collisions are what it is there to show).
  std::string verdict(const Job& job, std::vector<std::string>& all, std::string& why) const {
    return judge_run(spec_.study, job.status, job.has_summary ? &job.summary : nullptr, all, why);
  }

 private:
  bool ok(const Job& job) const {
    std::vector<std::string> all;
    std::string why;
    return verdict(job, all, why).empty();
  }

  pid_t launch(Job& job, int slot) {
    const ExperimentRun& r = spec_.runs[job.run];
    std::error_code ec;
    fs::create_directories(job.dir, ec);
    fs::remove(job.dir / "summary.json", ec);
    std::string cmd = "SELFMOTION_DOMAIN=" + std::to_string(options_.domain_base + 1 + static_cast<std::uint32_t>(slot)) +
                      " exec " + shell_quote(options_.self) + " run " + shell_quote(r.graph) + " --summary " +
                      shell_quote((job.dir / "summary.json").string());
    if (r.has_recorder) cmd += " --set " + shell_quote(recorder_override(job.dir.string()));
    for (const auto& p : r.scene_params) cmd += " --set " + shell_quote(p + "=" + yaml_quoted(job.scene_file.string()));
    for (const auto& s : r.sets) cmd += " --set " + shell_quote(s);
    for (const auto& s : options_.sets) cmd += " --set " + shell_quote(s);
    // Side by side, every bus port of slot k is shifted by 100 k.
    for (const auto& [param, port] : r.ports) {
      if (slot > 0) cmd += " --set " + shell_quote(param + "=" + std::to_string(port + 100LL * slot));
    }
    cmd += " > " + shell_quote((job.dir / "log.txt").string()) + " 2>&1";
    std::fflush(stdout);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    return pid;
  }

  void collect(Job& job) {
    const fs::path file = job.dir / "summary.json";
    std::error_code ec;
    if (!fs::exists(file, ec)) return;
    try {
      std::ifstream(file) >> job.summary;
      job.has_summary = true;
    } catch (const std::exception&) {
      job.has_summary = false;
    }
  }

  const ExperimentSpec& spec_;
  const StudyOptions& options_;
};

double get(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}

// Gnuplot: writes SCRIPT next to the PNG and runs it.
bool gnuplot(const fs::path& out, const std::string& file, const std::string& body, std::string& error) {
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1000,600 font 'sans,11'\nset output " << gp_string((out / file).string())
     << "\nset termoption noenhanced\nset grid\nset key below box\n"
     << body;
  return run_gnuplot(out, file, gp.str(), error);
}

}  // namespace

int run_study(const ExperimentSpec& spec, const StudyOptions& options) {
  const SceneStudy& study = spec.study;
  const fs::path out = options.out;
  std::error_code ec;
  auto run_index = [&](const std::string& name) {
    for (std::size_t i = 0; i < spec.runs.size(); ++i)
      if (spec.runs[i].name == name) return i;
    return spec.runs.size();
  };
  const std::size_t reference = run_index(study.reference), classify = run_index(study.classify);
  Pool pool(spec, options);

  // 1. The reference run on the base scene: its elbow path places the obstacles.
  std::printf("== study %s: seed %llu, reference run '%s' on %s\n", spec.name.c_str(),
              static_cast<unsigned long long>(study.seed), study.reference.c_str(), study.base_scene.c_str());
  Job ref;
  ref.scene = SIZE_MAX;
  ref.run = reference;
  ref.dir = out / "reference";
  ref.scene_file = study.base_scene;
  fs::remove_all(ref.dir, ec);
  std::vector<Job*> ref_jobs{&ref};
  pool.run(ref_jobs, "reference");
  std::vector<std::string> all;
  std::string why;
  scene::Scene base;
  std::vector<DrawnScene> scenes;
  try {
    if (!ref.has_summary || (ref.summary.contains("outcome") && ref.summary["outcome"] != "done")) {
      throw std::runtime_error("the reference run did not finish its task (" + (ref.dir / "log.txt").string() +
                               "): " + pool.verdict(ref, all, why) + " " + why);
    }
    base = scene::load_scene_file(study.base_scene);
    const std::string urdf = study.urdf.empty() ? base.robot.urdf : study.urdf;
    if (urdf.empty()) throw std::runtime_error(study.base_scene + ": names no robot URDF; give scenes.urdf");
    ArmSweep sweep(urdf, study.geometry, read_arm_path((ref.dir / "joint_state.csv").string()), base.robot.X_WB);
    {
      // Where the obstacles can go: the reference elbow's path.
      Eigen::Vector3d e0, e, v;
      sweep.elbow(0.0, e0, v);
      std::string line;
      for (double t = 2.0; t <= sweep.path().t.back() + 1e-9; t += 1.0) {
        sweep.elbow(t, e, v);
        line += (line.empty() ? "" : ", ") + fmt(t, 3) + " s: " + fmt(1e3 * (e - e0).norm(), 3) + " mm";
      }
      std::printf("== reference elbow from (%.3f, %.3f, %.3f) m, moved by %s\n", e0.x(), e0.y(), e0.z(), line.c_str());
    }
    scenes = draw_scenes(study, base, sweep);
  } catch (const scene::SceneError& e) {
    for (const auto& d : e.diagnostics()) std::fprintf(stderr, "%s\n", d.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "selfmotion experiment: %s\n", e.what());
    return 1;
  }
  fs::create_directories(out / "scenes", ec);
  std::size_t invalid = 0;
  for (const auto& s : scenes) {
    std::ofstream(out / "scenes" / (s.id + ".yaml")) << s.yaml;
    invalid += s.invalid ? 1 : 0;
  }
  std::printf("== %zu scenes drawn into %s (%zu invalid: the arm starts within d_safe = %g m)\n", scenes.size(),
              (out / "scenes").c_str(), invalid, study.d_safe);
  if (options.scenes_only) {
    for (const auto& s : scenes) {
      std::printf("   %-24s %-8s start distance %6.1f mm%s%s\n", s.id.c_str(), to_string(s.kind), 1e3 * s.start_distance,
                  s.moving ? ", moving" : "", s.invalid ? ", invalid" : "");
    }
    return 0;
  }

  // 2. Every run on every valid scene, the classifying run first.
  std::vector<std::vector<Job>> jobs(scenes.size(), std::vector<Job>(spec.runs.size()));
  std::vector<Job*> first, rest;
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    if (scenes[s].invalid) continue;
    for (std::size_t r = 0; r < spec.runs.size(); ++r) {
      Job& j = jobs[s][r];
      j.scene = s;
      j.run = r;
      j.dir = out / scenes[s].id / spec.runs[r].name;
      j.scene_file = fs::absolute(out / "scenes" / (scenes[s].id + ".yaml"));
      (r == classify ? first : rest).push_back(&j);
    }
  }
  pool.run(first, "classify (" + study.classify + ")");
  pool.run(rest, "runs");

  // 3. Classes, verdicts, the CSV.
  std::vector<std::string> cls(scenes.size());
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    if (scenes[s].invalid) {
      cls[s] = "invalid";
      continue;
    }
    const Job& b = jobs[s][classify];
    if (!b.has_summary || !b.summary.contains("collided") || !b.summary["collided"].is_boolean()) cls[s] = "unclassified";
    else cls[s] = b.summary["collided"].get<bool>() ? "hard" : "easy";
  }
  std::ofstream csv(out / "scenes.csv");
  csv << "scene,family,kind,moving,class,radius_m,length_m,size_x_m,size_y_m,size_z_m,x_m,y_m,z_m,t_cross_s,clearance_m,"
         "speed_m_s,start_distance_m";
  for (const auto& r : spec.runs) {
    for (const char* c : {"result", "failures", "min_distance_m", "max_ee_error_moving_m", "final_ee_error_m", "outcome",
                          "realtime_factor"})
      csv << "," << r.name << "." << c;
  }
  csv << "\n";
  json runs_json = json::object();
  struct Tally {
    int hard = 0, hard_ok = 0, easy = 0, easy_ok = 0;
    std::map<std::string, int> failures_hard, failures_easy;
    std::map<std::string, std::pair<int, int>> families;  // hard scenes, successes
    std::vector<double> rt, d_hard;
  };
  std::vector<Tally> tally(spec.runs.size());
  std::vector<std::string> failure_lines;
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const DrawnScene& d = scenes[s];
    const auto& o = d.obstacle;
    const Eigen::Vector3d p = o.X_WO.translation();
    const bool box = o.shape == scene::Shape::kBox;
    csv << d.id << "," << d.family << "," << to_string(d.kind) << "," << (d.moving ? "true" : "false") << "," << cls[s]
        << "," << (box ? "" : fmt(o.radius, 6)) << "," << (o.shape == scene::Shape::kCapsule ? fmt(o.length, 6) : "") << ","
        << (box ? fmt(o.box_size.x(), 6) : "") << "," << (box ? fmt(o.box_size.y(), 6) : "") << ","
        << (box ? fmt(o.box_size.z(), 6) : "") << "," << fmt(p.x(), 6) << "," << fmt(p.y(), 6) << "," << fmt(p.z(), 6)
        << "," << fmt(d.t_cross, 6) << "," << fmt(d.clearance, 6) << "," << fmt(d.speed, 6) << ","
        << fmt(d.start_distance, 6);
    for (std::size_t r = 0; r < spec.runs.size(); ++r) {
      const Job& j = jobs[s][r];
      if (d.invalid) {
        csv << ",,,,,,,";
        continue;
      }
      const std::string verdict = pool.verdict(j, all, why);
      std::string list;
      for (const auto& a : all) list += (list.empty() ? "" : ";") + a;
      const double rt = get(j.summary, "simulated_time_s") / get(j.summary, "duration_s");
      csv << "," << (verdict.empty() ? "ok" : verdict) << "," << list << "," << fmt(get(j.summary, "min_distance_m"), 6) << ","
          << fmt(get(j.summary, "max_ee_error_moving_m"), 6) << "," << fmt(get(j.summary, "final_ee_error_m"), 6) << ","
          << (j.summary.contains("outcome") && j.summary["outcome"].is_string() ? j.summary["outcome"].get<std::string>() : "")
          << "," << fmt(rt, 4);
      Tally& t = tally[r];
      if (std::isfinite(rt)) t.rt.push_back(rt);
      if (cls[s] == "hard") {
        ++t.hard;
        t.hard_ok += verdict.empty();
        auto& f = t.families[d.family];
        ++f.first;
        f.second += verdict.empty();
        for (const auto& a : all) ++t.failures_hard[a];
        t.d_hard.push_back(get(j.summary, "min_distance_m"));
        if (!verdict.empty() && r != classify)
          failure_lines.push_back("   " + d.id + " " + spec.runs[r].name + ": " + verdict + " (" + why + ")  " +
                                  (j.dir / "log.txt").string());
      } else if (cls[s] == "easy") {
        ++t.easy;
        t.easy_ok += verdict.empty();
        for (const auto& a : all) ++t.failures_easy[a];
        if (!verdict.empty() && r != classify)
          failure_lines.push_back("   " + d.id + " " + spec.runs[r].name + " (easy scene): " + verdict + " (" + why + ")");
      }
    }
    csv << "\n";
  }
  csv.close();

  // 4. Rates per run.
  int failures = 0;
  std::printf("\n%-20s %12s %12s %10s %10s   %s\n", "run", "hard ok", "easy ok", "rt median", "rt min", "failures on hard scenes");
  std::map<std::string, int> classes;
  for (const auto& c : cls) ++classes[c];
  for (std::size_t r = 0; r < spec.runs.size(); ++r) {
    Tally& t = tally[r];
    std::sort(t.rt.begin(), t.rt.end());
    const double rt_median = t.rt.empty() ? NAN : t.rt[t.rt.size() / 2], rt_min = t.rt.empty() ? NAN : t.rt.front();
    json fam = json::object();
    for (const auto& [name, c] : t.families)
      fam[name] = {{"hard_scenes", c.first}, {"hard_successes", c.second}, {"hard_success_rate", c.first ? 1.0 * c.second / c.first : NAN}};
    json agg = {{"label", spec.runs[r].label},
                {"hard_scenes", t.hard},
                {"hard_successes", t.hard_ok},
                {"hard_success_rate", t.hard ? 1.0 * t.hard_ok / t.hard : NAN},
                {"easy_scenes", t.easy},
                {"easy_successes", t.easy_ok},
                {"easy_success_rate", t.easy ? 1.0 * t.easy_ok / t.easy : NAN},
                {"failures_hard", t.failures_hard},
                {"failures_easy", t.failures_easy},
                {"families", fam},
                {"realtime_factor_median", rt_median},
                {"realtime_factor_min", rt_min}};
    std::string fl;
    for (const auto& [k, n] : t.failures_hard) fl += (fl.empty() ? "" : ", ") + k + " " + std::to_string(n);
    char hard[32], easy[32];
    std::snprintf(hard, sizeof hard, "%d/%d", t.hard_ok, t.hard);
    std::snprintf(easy, sizeof easy, "%d/%d", t.easy_ok, t.easy);
    std::printf("%-20s %12s %12s %9.1fx %9.1fx   %s\n", spec.runs[r].name.c_str(), hard, easy, rt_median, rt_min,
                fl.empty() ? "-" : fl.c_str());
    json checks = json::array();
    for (const auto& e : spec.runs[r].expect) {
      std::string check_why;
      const bool pass = e.check(agg, check_why);
      checks.push_back({{"check", check_why}, {"ok", pass}});
      if (!pass) {
        ++failures;
        std::printf("   FAILED %s: %s\n", spec.runs[r].name.c_str(), check_why.c_str());
      }
    }
    agg["expectations"] = checks;
    runs_json[spec.runs[r].name] = agg;
  }
  std::printf("scenes: %zu (", scenes.size());
  bool comma = false;
  for (const auto& [c, n] : classes) {
    std::printf("%s%d %s", comma ? ", " : "", n, c.c_str());
    comma = true;
  }
  std::printf(")\n");
  if (!failure_lines.empty()) {
    std::printf("not successful:\n");
    for (const auto& l : failure_lines) std::printf("%s\n", l.c_str());
  }
  if (classes.count("unclassified")) {
    std::printf("the classifying run '%s' did not finish on %d scene(s): see their log.txt\n", study.classify.c_str(),
                classes["unclassified"]);
    ++failures;
  }

  // 5. Plots: success per family, the least true distance, success against speed.
  std::string plot_error;
  {
    std::ofstream dat(out / "success_by_family.dat");
    dat << "family";
    for (std::size_t r = 0; r < spec.runs.size(); ++r) dat << " " << gp_string(spec.runs[r].label);
    dat << "\n";
    for (const auto& fam : study.families) {
      dat << gp_string(fam.name);
      for (std::size_t r = 0; r < spec.runs.size(); ++r) {
        const auto it = tally[r].families.find(fam.name);
        dat << " " << (it == tally[r].families.end() || !it->second.first ? std::string("-")
                                                                           : fmt(100.0 * it->second.second / it->second.first, 4));
      }
      dat << "\n";
    }
    dat.close();
    std::ostringstream body;
    body << "set datafile missing '-'\nset style data histograms\nset style histogram clustered gap 1\n"
         << "set style fill solid 0.8 border -1\nset yrange [0:105]\nset ylabel 'success on hard scenes [%]'\n"
         << "set title 'success per family (hard scenes: the baseline collides)'\nplot ";
    for (std::size_t r = 0; r < spec.runs.size(); ++r)
      body << (r ? ", " : "") << gp_string((out / "success_by_family.dat").string()) << " using " << r + 2
           << ":xtic(1) title columnhead";
    body << "\n";
    if (!gnuplot(out, "success_by_family.png", body.str(), plot_error)) ++failures;
  }
  {
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& t : tally)
      for (double d : t.d_hard)
        if (std::isfinite(d)) lo = std::min(lo, d), hi = std::max(hi, d);
    if (std::isfinite(lo)) {
      const double bin = 0.002;
      const int b0 = static_cast<int>(std::floor(lo / bin)), b1 = static_cast<int>(std::floor(hi / bin));
      std::ofstream dat(out / "min_distance.dat");
      for (int b = b0; b <= b1; ++b) {
        dat << fmt(1e3 * (b + 0.5) * bin, 6);
        for (const auto& t : tally) {
          int n = 0;
          for (double d : t.d_hard) n += std::isfinite(d) && static_cast<int>(std::floor(d / bin)) == b;
          dat << " " << n;
        }
        dat << "\n";
      }
      dat.close();
      std::ostringstream body;
      body << "set title 'least true distance, arm to obstacle, on hard scenes (simulator)'\n"
           << "set xlabel 'least distance [mm] (2 mm bins)'\nset ylabel 'scenes'\nset yrange [0:*]\n"
           << "set xrange [" << 1e3 * std::min(b0 * bin, study.d_lim) - 2 << ":" << 1e3 * (b1 + 1) * bin + 2 << "]\n"
           << "set arrow from " << 1e3 * study.d_lim << ", graph 0 to " << 1e3 * study.d_lim
           << ", graph 1 nohead dt 2 lc rgb 'gray40'\nplot ";
      for (std::size_t r = 0; r < spec.runs.size(); ++r)
        body << (r ? ", " : "") << gp_string((out / "min_distance.dat").string()) << " using 1:" << r + 2
             << " with histeps lw 2 title " << gp_string(spec.runs[r].label);
      body << "\n";
      if (!gnuplot(out, "min_distance.png", body.str(), plot_error)) ++failures;
    }
  }
  {
    // Speed bins of 0.05 m/s; fixed obstacles at 0.
    std::map<int, std::vector<std::pair<int, int>>> bins;
    for (std::size_t s = 0; s < scenes.size(); ++s) {
      if (cls[s] != "hard") continue;
      const int b = scenes[s].moving ? 1 + static_cast<int>(std::floor(scenes[s].speed / 0.05)) : 0;
      auto& v = bins[b];
      v.resize(spec.runs.size());
      for (std::size_t r = 0; r < spec.runs.size(); ++r) {
        ++v[r].first;
        v[r].second += pool.verdict(jobs[s][r], all, why).empty();
      }
    }
    if (!bins.empty()) {
      std::ofstream dat(out / "success_vs_speed.dat");
      for (const auto& [b, v] : bins) {
        dat << fmt(b == 0 ? 0.0 : (b - 0.5) * 0.05, 4);
        for (const auto& [n, k] : v) dat << " " << fmt(100.0 * k / n, 4);
        dat << "\n";
      }
      dat.close();
      std::ostringstream body;
      body << "set title 'success on hard scenes against obstacle speed (0: fixed obstacles)'\n"
           << "set xlabel 'obstacle speed [m/s] (0.05 m/s bins)'\nset ylabel 'success [%]'\nset yrange [0:105]\n"
           << "set xrange [-0.02:" << 0.05 * bins.rbegin()->first + 0.02 << "]\nplot ";
      for (std::size_t r = 0; r < spec.runs.size(); ++r)
        body << (r ? ", " : "") << gp_string((out / "success_vs_speed.dat").string()) << " using 1:" << r + 2
             << " with linespoints lw 2 pt 7 title " << gp_string(spec.runs[r].label);
      body << "\n";
      if (!gnuplot(out, "success_vs_speed.png", body.str(), plot_error)) ++failures;
    }
  }
  if (!plot_error.empty()) std::printf("plot: FAILED: %s\n", plot_error.c_str());

  json classes_json = classes;
  std::ofstream(out / "summary.json") << json{{"experiment", spec.name},
                                              {"seed", study.seed},
                                              {"scenes", scenes.size()},
                                              {"classes", classes_json},
                                              {"runs", runs_json}}
                                             .dump(2)
                                      << "\n";
  std::printf("plots: %s, %s, %s\ncsv: %s\nsummary: %s\n%s\n", (out / "success_by_family.png").c_str(),
              (out / "min_distance.png").c_str(), (out / "success_vs_speed.png").c_str(), (out / "scenes.csv").c_str(),
              (out / "summary.json").c_str(), failures ? "experiment: FAILED" : "experiment: ok");
  return failures ? 1 : 0;
}

}  // namespace selfmotion::cli
