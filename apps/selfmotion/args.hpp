// A small argument reader for the subcommands: positional arguments plus --flag VALUE pairs.
#pragma once

#include <cstdio>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace selfmotion::cli {

class Args {
 public:
  // `with_value`: flags that take a value; `switches`: flags without one. Anything else that
  // starts with "--" is an error (error() is then non-empty).
  Args(int argc, char** argv, std::set<std::string> with_value, std::set<std::string> switches) {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--help" || a == "-h") {
        help_ = true;
      } else if (with_value.count(a)) {
        if (i + 1 >= argc) {
          error_ = a + " needs a value";
          return;
        }
        values_.push_back({a, argv[++i]});
      } else if (switches.count(a)) {
        values_.push_back({a, ""});
      } else if (a.size() > 1 && a[0] == '-') {
        error_ = "unknown option '" + a + "'";
        return;
      } else {
        positional_.push_back(a);
      }
    }
  }

  bool help() const { return help_; }
  const std::string& error() const { return error_; }
  const std::vector<std::string>& positional() const { return positional_; }
  bool has(const std::string& flag) const {
    for (const auto& v : values_) {
      if (v.flag == flag) return true;
    }
    return false;
  }
  std::optional<std::string> value(const std::string& flag) const {
    std::optional<std::string> last;
    for (const auto& v : values_) {
      if (v.flag == flag) last = v.value;
    }
    return last;
  }
  std::vector<std::string> values(const std::string& flag) const {
    std::vector<std::string> all;
    for (const auto& v : values_) {
      if (v.flag == flag) all.push_back(v.value);
    }
    return all;
  }

 private:
  struct Flag {
    std::string flag, value;
  };
  bool help_ = false;
  std::string error_;
  std::vector<std::string> positional_;
  std::vector<Flag> values_;
};

// Prints "selfmotion CMD: MESSAGE" plus the usage to stderr; returns exit code 2.
inline int usage_error(const char* command, const std::string& message, const char* usage) {
  std::fprintf(stderr, "selfmotion %s: %s\n\n%s", command, message.c_str(), usage);
  return 2;
}

}  // namespace selfmotion::cli
