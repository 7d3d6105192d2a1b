// The `exozero` command-line program. CLI11 lives only in this file; the work is in commands_*.
#include <CLI/CLI.hpp>
#include <iostream>

#include "app/commands.h"
#include "core/error.h"
#include "core/version.h"

int main(int argc, char** argv) {
  using namespace exo::app;
  CLI::App app{"exozero: zero-force (transparent) control of upper-limb exoskeletons"};
  app.set_version_flag("--version", std::string("exozero ") + exo::kVersion);
  app.require_subcommand(1);

  bool infoJson = false;
  auto* info = app.add_subcommand("info", "Versions of the linked libraries and a model summary");
  info->add_flag("--json", infoJson, "Print one JSON object");

  KinematicsOptions kin;
  std::string kinQ = "0,0,0,0,0";
  auto* kinematics = app.add_subcommand(
      "kinematics", "Joint frame origins, end effector and its 3x5 Jacobian at a configuration");
  kinematics->add_option("--exo", kin.preset, "Kinematic preset: anatomical | seed-dh")
      ->check(CLI::IsMember({"anatomical", "seed-dh"}));
  kinematics->add_option("--q", kinQ, "Joint angles q0,q1,q2,q3,q4 [rad]");
  kinematics->add_flag("--json", kin.json, "Print one JSON object");

  ExoSimOptions sim;
  std::string simQ = "0,0,0,0,0", simQd = "0,0,0,0,0";
  auto* exoSim = app.add_subcommand("exo-sim", "Simulate the exo alone from an initial state");
  exoSim->add_option("--exo", sim.preset, "Kinematic preset: anatomical | seed-dh")
      ->check(CLI::IsMember({"anatomical", "seed-dh"}));
  exoSim->add_option("--exo-file", sim.exoFile, "Exo parameter YAML file (instead of --exo)");
  exoSim->add_option("--q", simQ, "Initial joint angles [rad]");
  exoSim->add_option("--qdot", simQd, "Initial joint velocities [rad/s]");
  exoSim->add_option("--duration", sim.duration, "Simulated time [s]");
  exoSim->add_option("--controller", sim.controller, "none | gravity (u = G^(q), nominal model)");
  exoSim->add_flag("--json", sim.json, "Print one JSON object");

  try {
    app.parse(argc, argv);
    if (*info) return runInfo(infoJson);
    if (*kinematics) {
      kin.q = parseVector5(kinQ, "--q");
      return runKinematics(kin);
    }
    if (*exoSim) {
      sim.q = parseVector5(simQ, "--q");
      sim.qdot = parseVector5(simQd, "--qdot");
      return runExoSim(sim);
    }
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "exozero: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
