// What `selfmotion experiment` shares between a spec's plots and a study's: shell quoting, gnuplot
// strings, and running a gnuplot script written next to its PNG.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace selfmotion::cli {

// `s` as one word for /bin/sh.
inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// A gnuplot string literal.
inline std::string gp_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// Writes `script` to OUT/STEM.gp for the PNG `file` and runs gnuplot on it; false (with `error`)
// when gnuplot fails.
inline bool run_gnuplot(const std::filesystem::path& out, const std::string& file, const std::string& script,
                        std::string& error) {
  const std::filesystem::path path = out / (std::filesystem::path(file).stem().string() + ".gp");
  std::ofstream(path) << script;
  if (std::system(("gnuplot " + shell_quote(path.string()) + " 2>&1").c_str()) != 0) {
    error = "gnuplot failed on " + path.string();
    return false;
  }
  return true;
}

}  // namespace selfmotion::cli
