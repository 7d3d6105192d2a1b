#pragma once
/// Subject files (YAML) and subject specifications. Loaders are the only code here that opens
/// files; the physics takes HumanParams.
///
/// A subject file needs `sex`, `body_mass` and `height`; every other field defaults to the
/// anthropometric derivation (makeSubjectFromAnthropometry) and may be overridden:
///   name, strength_factor, segments.{upper_arm,forearm,hand}.{mass,length,com,inertia},
///   joints.<joint>.{lower,upper,stiffness,rest,damping,limit_stiffness,limit_damping},
///   muscles.<muscle>.{max_isometric_force,optimal_fiber_length,tendon_slack_length,
///     pennation_at_optimal,max_contraction_velocity,activation_time_constant,
///     deactivation_time_constant},
///   muscle_curves.{kshape_active,kshape_passive,fmax_muscle_strain,af,flen},
///   torque_actuators.<joint>.{max_torque,time_constant}, reserve_max_torque, sensory_delay,
///   reflex.{enabled,gain,velocity_threshold,delay},
///   tremor.{enabled,frequency,bandwidth,amplitude,seed}, cocontraction, motor_noise (both in
///   [0, 1], written only when not 0), tendon (rigid | compliant, written only when compliant).
/// Errors say FILE:LINE:COL, the key and the expected range. toYaml() writes every field with
/// round-trip precision, so load(toYaml(p)) == p.
#include <filesystem>
#include <string>

#include "core/yaml_reader.h"
#include "human_model/human_params.h"

namespace exo::human {

std::string toYaml(const HumanParams& p);
HumanParams subjectFromYaml(const YamlView& root);
HumanParams loadSubjectFile(const std::filesystem::path& path);
void saveSubjectFile(const std::filesystem::path& path, const HumanParams& p);

/// A preset name (male50, female50, female05, male95), `sample:SEED:INDEX` (default
/// population), or a path to a .yaml/.yml subject file.
HumanParams resolveSubject(const std::string& spec);

/// Field-by-field equality (for round-trip checks).
bool operator==(const HumanParams& a, const HumanParams& b);

}  // namespace exo::human
