#pragma once
// Running the SUMO command-line tools (netconvert, netgenerate) as child processes.

#include <string>
#include <vector>

namespace alvinn::drive {

// Runs `argv` (argv[0] looked up on PATH) with stdout and stderr appended to `log_file`,
// waits, and returns its exit status (128 + signal when killed; 127 when it cannot start).
// Sets SUMO_HOME=/usr/share/sumo for the child unless already set.
int run_command(const std::vector<std::string>& argv, const std::string& log_file);

// The last `max_lines` lines of a text file ("" when unreadable), for error messages.
std::string tail_of_file(const std::string& file, int max_lines);

}  // namespace alvinn::drive
