// `guk validate S.json|PRESET`: prints the diagnostics JSON; exit 2 when invalid.

#include <iostream>

#include "engine/diagnostics.h"
#include "server/cli.h"
#include "server/cli_input.h"

namespace guk::cli {

int ValidateCommand(const std::vector<std::string>& args) {
  if (args.size() != 1) {
    std::cerr << "error: usage: guk validate SCENARIO.json|PRESET\n";
    return kExitBadInput;
  }
  LoadedDocument loaded = LoadDocument(args[0]);
  if (!loaded.doc) {
    PrintErrors(loaded.errors, args[0]);
    return kExitBadInput;
  }
  const Diagnostics diagnostics = Diagnose(*loaded.doc);
  std::cout << ToJson(diagnostics).dump(2) << '\n';
  if (!diagnostics.valid) {
    PrintErrors(diagnostics.errors, args[0]);
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace guk::cli
