#pragma once
/// The `exozero human --subject SPEC [--json]` report: segment masses [kg], lengths [m], COMs
/// [m, segment frame], principal inertias about the COM [kg m^2]; per muscle its max isometric
/// force (x strength factor, as simulated) [N], optimal fibre and tendon slack lengths [m] and
/// its elbow moment arm at 90 deg elbow flexion, other joints at zero [m].
/// JSON: {"subject": {...}, "segments": {upper_arm|forearm|hand: {mass, length, com, inertia}},
///        "muscles": {NAME: {max_isometric_force, optimal_fiber_length, tendon_slack_length,
///                           elbow_moment_arm_90deg}}}.
/// No Simbody or CLI types in this header.
#include <string>

#include "human_model/human_params.h"

namespace exo::human {

std::string formatHumanReport(const HumanParams& p, bool json);

}  // namespace exo::human
