// Test support: run a command line in a child process, with a time limit, capturing its output.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace selfmotion::testing {

struct ProcessResult {
  int exit_code = -1;  // -1: killed at the time limit or by a signal
  std::string out;     // stdout and stderr, interleaved
  double seconds = 0;
};

// Wall-clock limits scale with the build: sanitized code runs several times slower
// (SELFMOTION_TEST_TIME_SCALE, set by selfmotion_add_test in a SELFMOTION_SANITIZE build).
#ifndef SELFMOTION_TEST_TIME_SCALE
#define SELFMOTION_TEST_TIME_SCALE 1
#endif
constexpr double kTestTimeScale = SELFMOTION_TEST_TIME_SCALE;

// Runs `command` through /bin/sh with stdout and stderr into a temporary file; killed after
// time_limit_s (times kTestTimeScale).
inline ProcessResult run_process(const std::string& command, double time_limit_s = 60) {
  time_limit_s *= kTestTimeScale;
  char path[] = "/tmp/selfmotion_test_XXXXXX";
  const int fd = mkstemp(path);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fd, 1);
    dup2(fd, 2);
    setpgid(0, 0);
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  ProcessResult r;
  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(time_limit_s)) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      status = -1;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (status != -1 && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  close(fd);
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  r.out = ss.str();
  unlink(path);
  return r;
}

// A command line started in the background (its own process group), output into a file; for
// tests that stop a run on an event rather than after a wall-clock --duration.
struct Spawned {
  pid_t pid = -1;
  std::string output_path;
  std::chrono::steady_clock::time_point t0;
};

inline Spawned spawn_process(const std::string& command) {
  Spawned p;
  char path[] = "/tmp/selfmotion_test_XXXXXX";
  const int fd = mkstemp(path);
  p.output_path = path;
  p.t0 = std::chrono::steady_clock::now();
  p.pid = fork();
  if (p.pid == 0) {
    dup2(fd, 1);
    dup2(fd, 2);
    setpgid(0, 0);
    // exec env: the command itself, not a shell around it, gets the signal and gives the exit
    // code (env takes leading VAR=value assignments, exec alone would not).
    const std::string line = "exec env " + command;
    execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(p.pid, p.pid);  // also here: the signal below must find the group however the race goes
  close(fd);
  return p;
}

// True once the spawned process has ended by itself (then `result` holds its end).
inline bool process_ended(Spawned& p, ProcessResult& result) {
  int status = 0;
  if (p.pid < 0 || waitpid(p.pid, &status, WNOHANG) != p.pid) return false;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - p.t0).count();
  std::ifstream f(p.output_path);
  std::stringstream ss;
  ss << f.rdbuf();
  result.out = ss.str();
  unlink(p.output_path.c_str());
  p.pid = -1;
  return true;
}

// Sends `signal` to the spawned process group and waits for its end (SIGKILL after the limit).
inline ProcessResult stop_process(Spawned& p, int signal = SIGINT, double time_limit_s = 60) {
  time_limit_s *= kTestTimeScale;
  ProcessResult r;
  if (p.pid < 0) return r;
  kill(-p.pid, signal);
  const auto sent = std::chrono::steady_clock::now();
  while (!process_ended(p, r)) {
    if (std::chrono::steady_clock::now() - sent > std::chrono::duration<double>(time_limit_s)) {
      kill(-p.pid, SIGKILL);
      int status = 0;
      waitpid(p.pid, &status, 0);
      p.pid = -1;
      r.exit_code = -1;
      unlink(p.output_path.c_str());
      return r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return r;
}

inline std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

inline void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace selfmotion::testing
