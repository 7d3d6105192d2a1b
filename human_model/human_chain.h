#pragma once
/// The human arm as an Eigen serial chain (core/serial_chain.h), for an internal model that runs
/// compact recursive dynamics instead of a Simbody system (docs/architecture.md "Design decisions"): the shoulder
/// gimbal as three intersecting revolute axes with two massless intermediate links (exactly
/// Simbody's Gimbal, whose generalised speeds are the angle rates), the elbow pin and the
/// pronation pin, in the convention order and signs of docs/conventions.md (abduction about
/// -x, so q_1 = -gimbal q_1), gravity g along -y of ground. The same frames as
/// addHumanToSystem (read from a Simbody system built once), the segments' de Leva inertias.
/// calcInverseDynamics(q, q', q'') equals HumanHandles::calcInverseDynamics to 1e-12
/// (tests/human_model/test_human_chain.cpp).
#include "core/serial_chain.h"
#include "core/types.h"
#include "human_model/human_params.h"

namespace exo::human {

SerialChain<kNumJoints> makeHumanChain(const HumanParams& params, double gravity = 9.80665);

}  // namespace exo::human
