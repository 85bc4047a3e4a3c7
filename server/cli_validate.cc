// `guk validate [--expanded] S.json|PRESET`: prints the diagnostics JSON; exit 2 when invalid.
// --expanded adds "expanded": the scenario in its explicit v1 form, generators expanded (what
// the engine runs; stored runs keep the document as given).

#include <iostream>

#include "engine/diagnostics.h"
#include "engine/scenario/diagnostics_json.h"
#include "engine/scenario/scenario_json.h"
#include "engine/scenario_config.h"
#include "server/cli.h"
#include "server/cli_input.h"

namespace guk::cli {

int ValidateCommand(const ValidateArgs& args) {
  const std::string& input = args.input;
  LoadedDocument loaded = LoadDocument(input);
  if (!loaded.doc) {
    PrintErrors(loaded.errors, input);
    return kExitBadInput;
  }
  const Diagnostics diagnostics = Diagnose(*loaded.doc);
  nlohmann::json out = ToJson(diagnostics);
  if (args.expanded && diagnostics.valid) {
    const ParseResult parsed = ParseScenario(*loaded.doc);
    if (parsed.scenario) out["expanded"] = ScenarioToJson(*parsed.scenario);
  }
  std::cout << out.dump(2) << '\n';
  if (!diagnostics.valid) {
    PrintErrors(diagnostics.errors, input);
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace guk::cli
