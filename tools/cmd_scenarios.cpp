// `alvinn scenarios`: lists the built-in scenarios (the first is the default).

#include <cstdio>

#include "drive/world/generated_networks.h"
#include "drive/world/scenario.h"
#include "tools/commands.h"

namespace alvinn::tools {

void register_scenarios(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("scenarios", "List the built-in driving scenarios");
  cmd->callback([]() {
    const auto list = drive::builtin_scenarios();
    for (std::size_t i = 0; i < list.size(); ++i) {
      std::printf("%-12s %s%s\n", list[i].name.c_str(), list[i].description.c_str(),
                  list[i].name == drive::default_scenario_name() ? "  [default]" : "");
    }
    // Generated on demand with netgenerate; any seed, 1-4 lanes, with or without signals.
    for (const auto& f : drive::generated_families())
      std::printf("%-12s %s\n", f.syntax.c_str(), f.description.c_str());
    std::printf("%-12s %s\n", "",
                "generated options: NAME:SEED:lanes=1..4 (default 2), :signals=0 (default: "
                "lights on about half the crossings)");
  });
}

}  // namespace alvinn::tools
