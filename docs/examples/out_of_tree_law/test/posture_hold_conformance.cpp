// The control-law conformance suite of selfmotion on posture_hold: the cases every built-in law
// passes (ControlLawConformance/posture_hold.*), the law loaded by name from this build.
#include "selfmotion/testing/control_law_conformance.hpp"

SELFMOTION_CONTROL_LAW_CONFORMANCE({.law = "posture_hold", .plugin_dirs = {PLUGIN_DIR}});
