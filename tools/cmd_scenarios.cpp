// `alvinn scenarios`: lists the built-in scenarios (the first is the default).

#include <cstdio>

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
  });
}

}  // namespace alvinn::tools
