// A small argument reader for the subcommands: positional arguments plus --flag VALUE (or
// --flag=VALUE) pairs, and the checks every command shares: positive numbers, DDS domain ids,
// output paths that can be written.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace selfmotion::cli {

class Args {
 public:
  // `with_value`: flags that take a value (as the next argument or after '='); `switches`: flags
  // without one. Anything else that starts with "-" is an error (error() is then non-empty).
  Args(int argc, char** argv, std::set<std::string> with_value, std::set<std::string> switches) {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      std::string flag = a;
      std::optional<std::string> inline_value;
      if (a.rfind("--", 0) == 0) {
        if (const auto eq = a.find('='); eq != std::string::npos) {
          flag = a.substr(0, eq);
          inline_value = a.substr(eq + 1);
        }
      }
      if (a == "--help" || a == "-h") {
        help_ = true;
      } else if (with_value.count(flag)) {
        if (inline_value) {
          values_.push_back({flag, *inline_value});
        } else if (i + 1 >= argc) {
          error_ = flag + " needs a value";
          return;
        } else {
          values_.push_back({flag, argv[++i]});
        }
      } else if (switches.count(flag)) {
        if (inline_value) {
          error_ = flag + " takes no value";
          return;
        }
        values_.push_back({flag, ""});
      } else if (a.size() > 1 && a[0] == '-') {
        error_ = "unknown option '" + flag + "'";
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

// A finite number > 0 that is the whole of `text` (std::stod would take "5x" as 5).
// `what` names the option in the message, e.g. "--duration".
inline bool parse_positive(const std::string& what, const std::string& text, double& out, std::string& error) {
  errno = 0;
  char* end = nullptr;
  const double v = text.empty() ? NAN : std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) {
    error = what + " " + text + ": expected a positive number";
    return false;
  }
  if (v <= 0) {
    error = what + " " + text + ": must be positive";
    return false;
  }
  out = v;
  return true;
}

// A whole number > 0 that is the whole of `text`.
inline bool parse_count(const std::string& what, const std::string& text, long& out, std::string& error) {
  errno = 0;
  char* end = nullptr;
  const long v = text.empty() ? 0 : std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
    error = what + " " + text + ": expected a positive whole number";
    return false;
  }
  if (v <= 0) {
    error = what + " " + text + ": must be positive";
    return false;
  }
  out = v;
  return true;
}

// The highest DDS domain id: Cyclone DDS maps domain d to the UDP ports 7400 + 250 d + 0..11
// plus 2 per participant index (DDSI 9.6.1 with Cyclone's defaults: Ports/Base 7400,
// DomainGain 250, ParticipantGain 2, UnicastDataOffset 11). Measured with Cyclone 0.10.2:
// dds_create_participant accepts 0..232 with participant index 0 and refuses 233 ("resulting
// port numbers (65660, 65661) are out of range"); with a graph's max_participants up to 120,
// 231 is the last domain whose ports all fit in 16 bits. The project keeps 0..230, the bound the
// graph loader gives `domain:` too. DDS_DOMAIN_DEFAULT (0xffffffff, "the configuration's
// domain") is not a domain of its own and is refused like any other out-of-range id.
inline constexpr std::uint32_t kMaxDomain = 230;

inline bool parse_domain(const std::string& what, const std::string& text, std::uint32_t& out, std::string& error) {
  errno = 0;
  char* end = nullptr;
  const long long v = text.empty() ? 0 : std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
    error = what + " " + text + ": expected a DDS domain id, a whole number in 0.." + std::to_string(kMaxDomain);
    return false;
  }
  if (v < 0 || v > static_cast<long long>(kMaxDomain)) {
    error = what + " " + text + ": out of range; DDS domain ids are 0.." + std::to_string(kMaxDomain) +
            " with the default port mapping (UDP port 7400 + 250 per domain must fit in 16 bits)";
    return false;
  }
  out = static_cast<std::uint32_t>(v);
  return true;
}

// $SELFMOTION_DOMAIN when set: false (with `error`) when it is not a valid domain id.
inline bool env_domain(std::optional<std::uint32_t>& out, std::string& error) {
  const char* env = std::getenv("SELFMOTION_DOMAIN");
  if (!env) return true;
  std::uint32_t d = 0;
  if (!parse_domain("$SELFMOTION_DOMAIN", env, d, error)) return false;
  out = d;
  return true;
}

// Why `file` cannot be written, or "" when it can: its folder exists and takes the file. The
// file is really opened for writing (and removed again when it did not exist before), so what
// the permissions or the file system refuse is found here, before any run.
inline std::string output_file_problem(const std::string& file) {
  namespace fs = std::filesystem;
  if (file.empty()) return "empty path";
  const fs::path path(file);
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  std::error_code ec;
  if (fs::is_directory(path, ec)) return "is a directory";
  const auto st = fs::status(parent, ec);
  if (!fs::exists(st)) return "directory " + parent.string() + " does not exist";
  if (!fs::is_directory(st)) return parent.string() + " is not a directory";
  const bool existed = fs::exists(path, ec);
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return std::string(existed ? "cannot write: " : "cannot create: ") + std::strerror(errno);
  ::close(fd);
  if (!existed) ::unlink(file.c_str());
  return {};
}

// Why `dir` cannot be an output folder, or "" when it is one (created when missing, and a file
// created and removed in it).
inline std::string output_dir_problem(const std::string& dir) {
  namespace fs = std::filesystem;
  if (dir.empty()) return "empty path";
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) return "exists and is not a directory";
  fs::create_directories(dir, ec);
  if (ec) return "cannot create: " + ec.message();
  std::string probe = (fs::path(dir) / ".selfmotion_write_test_XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) return std::string("cannot write into it: ") + std::strerror(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return {};
}

}  // namespace selfmotion::cli
