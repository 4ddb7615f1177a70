// Stands in for `selfmotion robot` in a build configured without the arm library.
#include <cstdio>

#include "commands.hpp"

namespace selfmotion::cli {
int robot_command(int, char**) {
  std::fprintf(stderr, "selfmotion robot: this build has no arm library\n");
  return 1;
}
}  // namespace selfmotion::cli
