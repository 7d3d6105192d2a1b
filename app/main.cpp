#include <CLI/CLI.hpp>
#include <iostream>

#include "core/error.h"
#include "core/version.h"
#include "human_model/human_report.h"
#include "human_model/subject_io.h"

int main(int argc, char** argv) {
  CLI::App app{"exozero: zero-force control of upper-limb exoskeletons"};
  app.set_version_flag("--version", std::string("exozero ") + exo::kVersion);

  // exozero human --subject SPEC [--json]: the human arm model of one subject.
  std::string subject = "male50";
  bool json = false;
  CLI::App* human = app.add_subcommand("human", "print a subject's arm segments and muscles");
  human->add_option("--subject", subject,
                    "male50 | female50 | female05 | male95 | sample:SEED:INDEX | FILE.yaml")
      ->capture_default_str();
  human->add_flag("--json", json, "one JSON object instead of text");

  CLI11_PARSE(app, argc, argv);
  try {
    if (human->parsed())
      std::cout << exo::human::formatHumanReport(exo::human::resolveSubject(subject), json);
  } catch (const exo::Error& e) {
    std::cerr << "exozero: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
