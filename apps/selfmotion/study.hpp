// `selfmotion experiment` on a study (a spec with `scenes:`): study_command.cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "experiment_spec.hpp"

namespace selfmotion::cli {

struct StudyOptions {
  std::filesystem::path out;
  int jobs = 1;                   // runs side by side; slot k uses domain base + 1 + k, ports + 100 k
  std::uint32_t domain_base = 0;  // $SELFMOTION_DOMAIN
  std::string self;               // this executable
  std::vector<std::string> sets;  // the command line's --set, after each run's own
  bool scenes_only = false;       // --scenes-only: the reference run and the drawn scenes, no more
};

// Runs the study; 0 when every expectation holds, 1 when one fails or a run could not be
// classified, 2 when the drawn scenes cannot be made (a bad base scene).
int run_study(const ExperimentSpec& spec, const StudyOptions& options);

}  // namespace selfmotion::cli
