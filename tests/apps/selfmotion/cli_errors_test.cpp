// Every command of the CLI with bad arguments and bad files: each ends by itself, fast, with
// exit 1 or 2 (the one the case names) and the message the case names as its first line; none
// ends in an uncaught exception ("terminate called") or a signal. Nothing here runs a graph
// beyond its configure step, so nothing waits on a clock.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "support/process.hpp"

namespace {

namespace fs = std::filesystem;
using selfmotion::testing::run_process;
using selfmotion::testing::write_file;

const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
const std::string kSource = SELFMOTION_SOURCE_DIR;
const std::string kGraph = kSource + "/configs/solar_panel.yaml";
const std::string kUrdf = kSource + "/configs/robots/hit_arm.urdf";

// A folder of this test's own files (specs, graphs), made once.
const std::string& dir() {
  static const std::string d = [] {
    const std::string p = "/tmp/selfmotion_cli_errors_test";
    fs::remove_all(p);
    fs::create_directories(p + "/recording");
    return p;
  }();
  return d;
}

std::string file(const std::string& name, const std::string& text) {
  const std::string p = dir() + "/" + name;
  write_file(p, text);
  return p;
}

std::string first_line(const std::string& out) { return out.substr(0, out.find('\n')); }

struct Case {
  std::string args;   // after "selfmotion"
  int exit_code;
  std::string first;  // the first line of the output, exactly
};

void expect_case(const Case& c) {
  // The bad-input cases end in well under a second; 60 s is only a guard against a hang.
  const auto r = run_process("SELFMOTION_DOMAIN=150 " + kCli + " " + c.args + " 2>&1 </dev/null", 60);
  EXPECT_EQ(r.exit_code, c.exit_code) << "selfmotion " << c.args << "\n" << r.out;
  EXPECT_EQ(first_line(r.out), c.first) << "selfmotion " << c.args << "\n" << r.out;
  EXPECT_EQ(r.out.find("terminate called"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("internal error"), std::string::npos) << r.out;
}

void expect_cases(const std::vector<Case>& cases) {
  for (const Case& c : cases) expect_case(c);
}

TEST(CliErrors, Run) {
  expect_cases({
      {"run", 2, "selfmotion run: expected one GRAPH file"},
      {"run " + kGraph + " --bogus", 2, "selfmotion run: unknown option '--bogus'"},
      {"run " + kGraph + " --bogus=1", 2, "selfmotion run: unknown option '--bogus'"},
      {"run " + kGraph + " --view=yes", 2, "selfmotion run: --view takes no value"},
      {"run " + kGraph + " --duration", 2, "selfmotion run: --duration needs a value"},
      {"run " + kGraph + " --duration -5", 2, "selfmotion run: --duration -5: must be positive"},
      {"run " + kGraph + " --duration=0", 2, "selfmotion run: --duration 0: must be positive"},
      {"run " + kGraph + " --duration 5x", 2, "selfmotion run: --duration 5x: expected a positive number"},
      {"run " + kGraph + " --duration=nan", 2, "selfmotion run: --duration nan: expected a positive number"},
      {"run " + kGraph + " --domain 999", 2,
       "selfmotion run: --domain 999: out of range; DDS domain ids are 0..230 with the default port mapping (UDP "
       "port 7400 + 250 per domain must fit in 16 bits)"},
      {"run " + kGraph + " --domain=-1", 2,
       "selfmotion run: --domain -1: out of range; DDS domain ids are 0..230 with the default port mapping (UDP "
       "port 7400 + 250 per domain must fit in 16 bits)"},
      {"run " + kGraph + " --domain 4294967295", 2,
       "selfmotion run: --domain 4294967295: out of range; DDS domain ids are 0..230 with the default port mapping "
       "(UDP port 7400 + 250 per domain must fit in 16 bits)"},
      {"run " + kGraph + " --domain 7.5", 2,
       "selfmotion run: --domain 7.5: expected a DDS domain id, a whole number in 0..230"},
      {"run " + kGraph + " --log-level=loud", 2, "selfmotion run: --log-level: unknown level 'loud'"},
      {"run " + kGraph + " --summary /no/such/dir/s.json", 2,
       "selfmotion run: --summary /no/such/dir/s.json: directory /no/such/dir does not exist"},
      {"run " + kGraph + " --summary=/proc/x", 2, "selfmotion run: --summary /proc/x: cannot create: No such file or directory"},
      {"run " + kGraph + " --summary " + dir(), 2, "selfmotion run: --summary " + dir() + ": is a directory"},
      {"run " + kGraph + " --summary " + file("plain", "x") + "/s.json", 2,
       "selfmotion run: --summary " + dir() + "/plain/s.json: " + dir() + "/plain is not a directory"},
      {"run /no/such/graph.yaml", 2, "/no/such/graph.yaml: error: cannot read graph file '/no/such/graph.yaml'"},
      {"run " + kGraph + " --set nosuch.x=1", 2, "--set nosuch.x=1: error: unknown node 'nosuch'"},
  });
  // $SELFMOTION_DOMAIN is checked like --domain.
  const auto r = run_process("SELFMOTION_DOMAIN=999 " + kCli + " run " + kGraph + " 2>&1", 60);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(first_line(r.out),
            "selfmotion run: $SELFMOTION_DOMAIN 999: out of range; DDS domain ids are 0..230 with the default port "
            "mapping (UDP port 7400 + 250 per domain must fit in 16 bits)");
}

// The recorder's output_dir is checked at configure: exit 2, before the first cycle. The graph
// is a lone recorder: nothing else to start.
TEST(CliErrors, RecorderOutputDir) {
  const std::string graph = file("recorder_only.yaml",
                                 "graph: recorder_only\nnodes:\n  recorder:\n    plugin: recorder\n    rate: 10\n"
                                 "    params: {output_dir: /proc/x/rec}\n");
  const std::string plain = file("plain_file", "x");
  expect_cases({
      {"run " + graph + " --log-level off", 2,
       "selfmotion run: node 'recorder' failed to configure: output_dir '/proc/x/rec': cannot create: No such file or directory"},
      {"run " + graph + " --log-level off --set recorder.output_dir=" + plain, 2,
       "selfmotion run: node 'recorder' failed to configure: output_dir '" + plain + "': exists and is not a directory"},
  });
}

TEST(CliErrors, ValidateGraphPlugins) {
  expect_cases({
      {"validate", 2, "selfmotion validate: expected one GRAPH file"},
      {"validate /no/such/graph.yaml", 2, "/no/such/graph.yaml: error: cannot read graph file '/no/such/graph.yaml'"},
      {"validate " + kGraph + " --set=controller", 2,
       "--set controller: error: expected NODE.PARAM=VALUE (or SECTION.ENTRY=VALUE: robot., world., known.)"},
      {"validate " + kGraph + " --set", 2, "selfmotion validate: --set needs a value"},
      {"graph", 2, "selfmotion graph: expected one GRAPH file"},
      {"graph /no/such/graph.yaml", 2, "/no/such/graph.yaml: error: cannot read graph file '/no/such/graph.yaml'"},
      {"graph " + kGraph + " --view=1", 2, "selfmotion graph: --view takes no value"},
      {"plugins --describe nosuch", 2, "selfmotion plugins: unknown plugin 'nosuch' (searched: " + std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins)"},
      {"plugins extra", 2, "selfmotion plugins: unexpected argument 'extra' (use --describe NAME)"},
      {"plugins --describe", 2, "selfmotion plugins: --describe needs a value"},
      {"plugins --markdown", 2, "selfmotion plugins: --markdown needs --describe NAME"},
      {"plugins --describe relay --ports", 2, "selfmotion plugins: --ports needs --markdown"},
      {"nosuch", 2, "selfmotion: unknown command 'nosuch'"},
      {"", 2, "selfmotion - a dataflow runtime for redundant-arm control"},
      {"validate " + file("empty_graph.yaml", ""), 2,
       dir() + "/empty_graph.yaml:1:1: error: a graph file must be a mapping with nodes: and connections:"},
      {"run " + dir(), 2, dir() + ": error: cannot read graph file '" + dir() + "'"},
  });
  // --opt=value is the same as --opt value.
  const auto ok = run_process(kCli + " validate " + kGraph + " --set=controller.nullspace_avoidance.K=5 2>&1", 60);
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
  const auto bad = run_process(kCli + " validate " + kGraph + " --set=controller.nullspace_avoidance.K=abc 2>&1", 60);
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
}

// The pages' tables come from here (docs/components/update_tables.sh); an empty default is "".
TEST(CliErrors, PluginsDescribeMarkdown) {
  const auto md = run_process(kCli + " plugins --describe controller --markdown 2>&1", 60);
  ASSERT_EQ(md.exit_code, 0) << md.out;
  EXPECT_EQ(md.out.rfind("| parameter | default | range | description |\n|---|---|---|---|\n", 0), 0u) << md.out;
  EXPECT_NE(md.out.find("| `urdf` | required (graph: `robot.urdf`) | |"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("| `tip` | \"\" (graph: `robot.tip`) | |"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("| `stale_state_ms` | 5 | [0.1, 10000] ms |"), std::string::npos) << md.out;
  const auto ports = run_process(kCli + " plugins --describe controller --markdown --ports 2>&1", 60);
  EXPECT_NE(ports.out.find("| `joint_state` | in, required | JointState |"), std::string::npos) << ports.out;
  const auto plain = run_process(kCli + " plugins --describe controller 2>&1", 60);
  EXPECT_NE(plain.out.find("default \"\""), std::string::npos) << plain.out;
  EXPECT_EQ(plain.out.find("default ,"), std::string::npos) << plain.out;
  // A law lists the diagnostics its status carries, with their units.
  const auto law = run_process(kCli + " plugins --describe nullspace_avoidance 2>&1", 60);
  ASSERT_EQ(law.exit_code, 0) << law.out;
  const std::size_t at = law.out.find("diagnostics:\n");
  ASSERT_NE(at, std::string::npos) << law.out;
  for (const char* line : {"  psi                  rad", "  x_N                  m", "  f_N                  N", "  Q                    N m"})
    EXPECT_NE(law.out.find(line, at), std::string::npos) << line << "\n" << law.out;
}

TEST(CliErrors, EchoSwitchRequest) {
  expect_cases({
      {"echo", 2, "selfmotion echo: expected one TOPIC"},
      {"echo sm/x --count 0", 2, "selfmotion echo: --count 0: must be positive"},
      {"echo sm/x --count=3x", 2, "selfmotion echo: --count 3x: expected a positive whole number"},
      {"echo sm/x --timeout -1", 2, "selfmotion echo: --timeout -1: must be positive"},
      {"echo sm/x --timeout=1s", 2, "selfmotion echo: --timeout 1s: expected a positive number"},
      {"echo sm/x --domain 231", 2,
       "selfmotion echo: --domain 231: out of range; DDS domain ids are 0..230 with the default port mapping (UDP "
       "port 7400 + 250 per domain must fit in 16 bits)"},
      {"echo sm/x --host a", 2, "selfmotion echo: --host needs --graph"},
      {"echo sm/x --type=nosuch", 2, "selfmotion echo: --type nosuch: not a message type this selfmotion knows"},
      {"echo sm/x --graph /no/such/graph.yaml --host a", 2,
       "selfmotion echo: --graph /no/such/graph.yaml --host 'a': /no/such/graph.yaml: error: cannot read graph file '/no/such/graph.yaml'"},
      {"switch controller", 2, "selfmotion switch: wrong number of arguments"},
      {"switch controller a b", 2, "selfmotion switch: expected NODE LAW"},
      {"switch controller law --timeout 0", 2, "selfmotion switch: --timeout 0: must be positive"},
      {"switch controller law --domain=x", 2,
       "selfmotion switch: --domain x: expected a DDS domain id, a whole number in 0..230"},
      {"switch controller " + std::string(130, 'l'), 2,
       "selfmotion switch: LAW '" + std::string(130, 'l') + "' is too long (at most 127 characters)"},
      {"request trajectory", 2, "selfmotion request: wrong number of arguments"},
      {"request trajectory hold --timeout=abc", 2, "selfmotion request: --timeout abc: expected a positive number"},
      {"request " + std::string(32, 'n') + " hold", 2,
       "selfmotion request: NODE '" + std::string(32, 'n') + "' is too long (at most 31 characters)"},
  });
}

TEST(CliErrors, ReplayRobot) {
  const std::string garbage = file("garbage.urdf", "<robot name='x'><link name='a'/><joint");
  expect_cases({
      {"replay", 2, "selfmotion replay: expected one recorder folder DIR"},
      {"replay /no/such/dir", 2, "selfmotion replay: /no/such/dir: no such folder"},
      {"replay " + garbage, 2, "selfmotion replay: " + garbage + ": not a folder"},
      {"replay " + dir() + "/recording --duration 0", 2, "selfmotion replay: --duration 0: must be positive"},
      {"replay " + dir() + "/recording --speed=fast", 2, "selfmotion replay: --speed fast: expected a positive number"},
      {"replay " + dir() + "/recording --domain 300", 2,
       "selfmotion replay: --domain 300: out of range; DDS domain ids are 0..230 with the default port mapping (UDP "
       "port 7400 + 250 per domain must fit in 16 bits)"},
      {"replay " + dir() + "/recording --graph /no/such/graph.yaml", 2,
       "/no/such/graph.yaml: error: cannot read graph file '/no/such/graph.yaml'"},
      {"replay " + dir() + "/recording --port '[1'", 2,
       "selfmotion replay port: error: '[1' is not valid YAML: end of sequence flow not found"},
      {"robot", 2, "selfmotion robot: expected one URDF file, got 0 arguments"},
      {"robot /no/such.urdf", 2, "selfmotion robot: /no/such.urdf: expected a readable URDF file, got none"},
      {"robot " + garbage, 2, "selfmotion robot: " + garbage + ": expected a URDF robot description, got one urdfdom cannot parse (urdfdom: Failed to read Element name)"},
      {"robot " + dir(), 2,
       "selfmotion robot: " + dir() + ": expected a URDF robot description, got one urdfdom cannot parse (urdfdom: Error "
       "document empty.)"},
      {"robot " + kUrdf + " --q 1,2", 2, "selfmotion robot: --q: expected 7 comma-separated numbers, got 2"},
      {"robot " + kUrdf + " --q=1,2,x,4,5,6,7", 2, "selfmotion robot: --q: expected numbers (radians), got 'x'"},
      {"robot " + kUrdf + " --tip nosuch", 2, "selfmotion robot: " + kUrdf + ": unknown tip frame 'nosuch': expected a link of the chain, one of base, link_1, "
       "link_2, link_3, link_4, link_5, link_6, link_7, tool0"},
  });
  const auto ok = run_process(kCli + " robot " + kUrdf + " --q=0,0.1,0,-1,0,0.5,0 --json 2>&1", 60);
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
}

// --- experiment specs -----------------------------------------------------------------------

std::string spec(const std::string& name, const std::string& text) { return file(name + ".yaml", text); }

// The spec cases name an output folder that cannot be made: should a spec that ought to be
// refused pass, the command stops there (exit 2, another message) instead of running it.
const std::string kNoOut = " --out /proc/x";

TEST(CliErrors, ExperimentArguments) {
  const std::string good = spec("good", "experiment: good\nruns:\n  - {name: a, graph: " + kGraph + "}\n");
  expect_cases({
      {"experiment", 2, "selfmotion experiment: expected one SPEC file"},
      {"experiment /no/such/spec.yaml", 2, "/no/such/spec.yaml: error: cannot read: No such file or directory"},
      {"experiment " + good + " --out /proc/x", 2, "selfmotion experiment: --out /proc/x: cannot create: No such file or directory"},
      {"experiment " + good + " --out=" + file("a_file", "x"), 2,
       "selfmotion experiment: --out " + dir() + "/a_file: exists and is not a directory"},
      {"experiment " + good + " --only b --out /proc/x", 2, "--only b: error: no such run (runs: a)"},
      {"experiment " + good + " --set nosuch.x=1 --out /proc/x", 2,
       "run 'a': --set nosuch.x=1: error: unknown node 'nosuch'"},
  });
  // Run i takes domain $SELFMOTION_DOMAIN + i: the last one must stay a domain.
  const auto r = run_process("SELFMOTION_DOMAIN=230 " + kCli + " experiment " + good + " --out /proc/x 2>&1", 60);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(first_line(r.out),
            "selfmotion experiment: run i takes DDS domain $SELFMOTION_DOMAIN + i: 230 + 1 runs passes the last domain, 230");
}

// A spec without expect: or plots: is a good spec (it used to abort with YAML::InvalidNode):
// here it gets as far as the output folder.
TEST(CliErrors, ExperimentWithoutExpectOrPlots) {
  const std::string s = spec("bare", "runs:\n  - name: a\n    graph: " + kGraph + "\n");
  expect_case({"experiment " + s + " --out /proc/x", 2, "selfmotion experiment: --out /proc/x: cannot create: No such file or directory"});
}

TEST(CliErrors, ExperimentSpecSchema) {
  const std::string f = dir() + "/";
  expect_cases({
      {"experiment " + spec("syntax", "runs: [\n") + kNoOut, 2, f + "syntax.yaml:2:1: error: end of sequence flow not found"},
      {"experiment " + spec("empty", "") + kNoOut, 2, f + "empty.yaml:1:1: error: expected a map with keys experiment, runs, agree, plots, scenes"},
      {"experiment " + spec("noruns", "experiment: x\n") + kNoOut, 2, f + "noruns.yaml:1:1: error: experiment spec: missing key 'runs'"},
      {"experiment " + spec("unknown", "experiment: x\nrun: []\nruns:\n  - {name: a, graph: " + kGraph + "}\n") + kNoOut, 2,
       f + "unknown.yaml:2:1: error: experiment spec: unknown key 'run' (valid: experiment, runs, agree, plots, scenes)"},
      {"experiment " + spec("runkeys", "runs:\n  - {grph: x.yaml, name: a, graph: " + kGraph + "}\n") + kNoOut, 2,
       f + "runkeys.yaml:2:6: error: runs[0]: unknown key 'grph' (valid: name, label, graph, set, expect, scene)"},
      {"experiment " + spec("nograph", "runs:\n  - {name: a, graph: missing.yaml}\n") + kNoOut, 2,
       f + "nograph.yaml:2:22: error: run 'a': graph " + f + "missing.yaml: no such file"},
      {"experiment " + spec("twice", "runs:\n  - {name: a, graph: " + kGraph + "}\n  - {name: a, graph: " + kGraph + "}\n") + kNoOut, 2,
       f + "twice.yaml:3:12: error: runs[1].name: run 'a' is named twice (first at line 2)"},
      {"experiment " + spec("badname", "runs:\n  - {name: ../up, graph: " + kGraph + "}\n") + kNoOut, 2,
       f + "badname.yaml:2:12: error: runs[0].name '../up': must be a plain folder name (no '/', not '.' or '..')"},
      {"experiment " + spec("runslist", "runs: {a: 1}\n") + kNoOut, 2, f + "runslist.yaml:1:7: error: runs: expected a list of runs (at least one)"},
  });
}

TEST(CliErrors, ExperimentExpectations) {
  const std::string f = dir() + "/";
  const std::string head = "runs:\n  - name: a\n    graph: " + kGraph + "\n    expect: ";
  expect_cases({
      {"experiment " + spec("ge", head + "{min_distance_m: \">= abc\"}\n") + kNoOut, 2,
       f + "ge.yaml:4:30: error: run 'a': expect.min_distance_m: '>= abc': expected true, false, \">= X\", \"<= X\", "
           "\"== X\", a number, \"LO .. HI\", or a word (e.g. outcome: done)"},
      {"experiment " + spec("range", head + "{final_distance_m: \"0.044 .. 0.040\"}\n") + kNoOut, 2,
       f + "range.yaml:4:32: error: run 'a': expect.final_distance_m: '0.044 .. 0.040': the range is empty (LO > HI)"},
      {"experiment " + spec("list", head + "[collided]\n") + kNoOut, 2,
       f + "list.yaml:4:13: error: run 'a': expect: expected a map of summary keys to expected values"},
      {"experiment " + spec("trail", head + "{final_repulsion_N: \"<= 5x\"}\n") + kNoOut, 2,
       f + "trail.yaml:4:33: error: run 'a': expect.final_repulsion_N: '<= 5x': expected true, false, \">= X\", \"<= X\", "
           "\"== X\", a number, \"LO .. HI\", or a word (e.g. outcome: done)"},
  });
}

// The runs' graphs are validated with their overrides before anything runs; their diagnostics
// carry the run's name, and a run's own set: entry is placed at its line in the spec.
TEST(CliErrors, ExperimentGraphsAndPlots) {
  const std::string f = dir() + "/";
  const std::string run = "runs:\n  - name: a\n    graph: " + kGraph + "\n";
  expect_cases({
      {"experiment " + spec("setnode", run + "    set: [nosuch.x=1]\n") + kNoOut, 2,
       "run 'a': " + f + "setnode.yaml:4:11: error: set: nosuch.x=1: unknown node 'nosuch'"},
      {"experiment " + spec("setvalue", run + "    set: [controller.nullspace_avoidance.K=abc]\n") + kNoOut, 2,
       "run 'a': " + f + "setvalue.yaml:4:11: error: node 'controller' law 'nullspace_avoidance' parameter 'K': "
                         "expected double, got 'abc'"},
      {"experiment " + spec("plotrun", run + "plots:\n  - {file: x.png, input: status, column: psi, runs: [a, b]}\n") + kNoOut, 2,
       f + "plotrun.yaml:5:57: error: plots[0].runs: unknown run 'b' (runs: a)"},
      {"experiment " + spec("plotcol", run + "plots:\n  - {file: x.png, input: status, column: nope}\n") + kNoOut, 2,
       f + "plotcol.yaml:5:42: error: plots[0] (x.png): input 'status' has no column 'nope' (columns: time_ns, cycle, "
           "mode, law, repulsion, d_min, ee_position_error, ee_orientation_error, errors, psi, x_N, f_N, Q)"},
      {"experiment " + spec("plotinput", run + "plots:\n  - {file: x.png, input: health, column: node, runs: [a]}\n") + kNoOut, 2,
       f + "plotinput.yaml:5:55: error: plots[0] (x.png): run 'a' records no input 'health' (its recorder "
           "records: command, distance, joint_state, reference, status, truth)"},
      {"experiment " + spec("plotkeys", run + "plots:\n  - {colour: red, file: x.png, input: status, column: psi}\n") + kNoOut, 2,
       f + "plotkeys.yaml:5:6: error: plots[0]: unknown key 'colour' (valid: file, title, input, column, scale, "
           "ylabel, lines, runs)"},
      {"experiment " + spec("plotnone", run + "plots:\n  - {file: x.png, input: status, column: psi, runs: []}\n") + kNoOut, 2,
       f + "plotnone.yaml:5:53: error: plots[0].runs: name one run or more"},
      {"experiment " + spec("agree", run + "agree:\n  - {runs: [a, c], key: final_distance_m, within: -1}\n") + kNoOut, 2,
       f + "agree.yaml:5:16: error: agree[0].runs: unknown run 'c' (runs: a)"},
  });
}

// Studies (docs/BENCHMARK.md): the scenes: section and the runs' scene: lists, each error with
// its place; a study's own options on a spec that is none.
TEST(CliErrors, ExperimentStudies) {
  const std::string f = dir() + "/";
  const std::string c = std::string(SELFMOTION_SOURCE_DIR) + "/configs/";
  const std::string head = "scenes:\n  seed: 1\n  base: " + c + "scenes/empty.yaml\n  geometry: " + c +
                           "robots/hit_arm.geometry.yaml\n  reference: a\n  classify: a\n";
  const std::string ball = "  families:\n    - {name: b, kind: sphere, count: 1}\n";
  const std::string run = "runs:\n  - {name: a, graph: " + kGraph + ", scene: [sim.scene]}\n";
  const std::string good = spec("study", head + ball + run);
  expect_cases({
      {"experiment " + spec("famkind", head + "  families:\n    - {name: b, kind: cube, count: 1}\n" + run) + kNoOut, 2,
       f + "famkind.yaml:8:23: error: family 'b': kind: expected panel, sphere or capsule, got 'cube'"},
      {"experiment " + spec("famkey", head + "  families:\n    - {name: b, kind: sphere, count: 1, tilt_deg: 5}\n" + run) + kNoOut, 2,
       f + "famkey.yaml:8:51: error: family 'b': 'tilt_deg' is a panel's key (this family is a sphere)"},
      {"experiment " + spec("famrange", head + "  families:\n    - {name: b, kind: sphere, count: 1, radius_m: [0.07, 0.03]}\n" + run) + kNoOut, 2,
       f + "famrange.yaml:8:51: error: family 'b': radius_m: the range is empty (LO > HI)"},
      {"experiment " + spec("famspeed", head + "  families:\n    - {name: b, kind: sphere, count: 1, speed_m_s: 0.1}\n" + run) + kNoOut, 2,
       f + "famspeed.yaml:8:52: error: family 'b': 'speed_m_s' needs moving: true"},
      {"experiment " + spec("panelpose", head + "  families:\n    - {name: p, kind: panel, count: 1}\n" + run) + kNoOut, 2,
       f + "panelpose.yaml:8:7: error: family 'p': a panel family needs position and normal (its reference pose)"},
      {"experiment " + spec("noref", head.substr(0, head.find("  reference")) + "  reference: z\n  classify: a\n" + ball + run) + kNoOut, 2,
       f + "noref.yaml:5:14: error: scenes.reference: unknown run 'z' (runs: a)"},
      {"experiment " + spec("noscene", head + ball + "runs:\n  - {name: a, graph: " + kGraph + "}\n") + kNoOut, 2,
       f + "noscene.yaml:10:5: error: run 'a': a study's run needs scene: [NODE.PARAM, ...], the parameters that take the scene file"},
      {"experiment " + spec("nostudy", "runs:\n  - {name: a, scene: [sim.scene], graph: " + kGraph + "}\n") + kNoOut, 2,
       f + "nostudy.yaml:2:22: error: run 'a': scene: only in a study (a spec with scenes:)"},
      {"experiment " + good + " --jobs 0" + kNoOut, 2, "selfmotion experiment: --jobs 0: must be positive"},
      {"experiment " + good + " --only a" + kNoOut, 2, "selfmotion experiment: --only: not for a study (every run goes on every scene)"},
      {"experiment " + spec("plain", run.substr(0, run.find(", scene")) + "}\n") + " --jobs 2" + kNoOut, 2,
       "selfmotion experiment: --jobs: only for a study (a spec with scenes:); a spec's runs go one after another"},
  });
  // A scene parameter the graph does not have: placed at the run's scene: list.
  const std::string bad = spec("sceneparam", head + ball + "runs:\n  - {name: a, graph: " + kGraph + ", scene: [sim.nosuch]}\n");
  const auto r = run_process(kCli + " experiment " + bad + kNoOut + " 2>&1", 60);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(first_line(r.out).rfind("run 'a': " + f + "sceneparam.yaml:10:", 0), 0u) << r.out;
  EXPECT_NE(first_line(r.out).find("unknown parameter 'nosuch'"), std::string::npos) << r.out;
}

// Every error at once, and none of the runs started: the count line names them all.
TEST(CliErrors, ExperimentReportsEveryErrorAtOnce) {
  const std::string s = spec("many", "experiment: many\nextra: 1\nruns:\n  - {name: a, graph: missing.yaml}\n"
                                     "  - {name: b, graph: " + kGraph + ", expect: {x: \">= y\"}, set: [nosuch.p=1]}\n"
                                     "plots:\n  - {file: p.png, input: status, column: psi, runs: [c]}\n");
  const auto r = run_process(kCli + " experiment " + s + " --out " + dir() + "/many_out 2>&1", 60);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("unknown key 'extra'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("missing.yaml: no such file"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("expect.x: '>= y'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unknown run 'c'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("run 'b': " + s + ":5:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("5 errors in " + s), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("== run"), std::string::npos) << "a run started:\n" << r.out;
  EXPECT_FALSE(fs::exists(dir() + "/many_out")) << "the output folder was made before the spec was checked";
}

// A run that does not succeed fails the experiment, with the reason: here its graph's own
// recorder node (named `rec`, so the experiment leaves its output_dir alone) refuses its folder.
TEST(CliErrors, ExperimentFailedRunIsReported) {
  const std::string graph = file("rec_only.yaml",
                                 "graph: rec_only\nnodes:\n  rec:\n    plugin: recorder\n    rate: 10\n"
                                 "    params: {output_dir: /proc/x/rec}\n");
  const std::string s = spec("failing", "experiment: failing\nruns:\n  - {name: a, graph: rec_only.yaml}\n");
  const std::string out = dir() + "/failing_out";
  const auto r = run_process("SELFMOTION_DOMAIN=150 " + kCli + " experiment " + s + " --out " + out + " 2>&1", 120);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("   run 'a' FAILED: exit 2, no summary written"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("experiment: FAILED"), std::string::npos) << r.out;
}

}  // namespace
