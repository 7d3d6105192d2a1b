#include <CLI/CLI.hpp>
#include <iostream>

#include "core/error.h"
#include "core/version.h"

int main(int argc, char** argv) {
  CLI::App app{"exozero: zero-force control of upper-limb exoskeletons"};
  app.set_version_flag("--version", std::string("exozero ") + exo::kVersion);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
