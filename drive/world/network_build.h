#pragma once
// Building SUMO networks with SUMO's own tools, in child processes (no libsumo, so safe
// before worker processes fork): netconvert for a scenario's network, netgenerate for the
// generated networks of the benchmark suites.

#include <cstdint>
#include <string>

#include "drive/world/scenario.h"

namespace alvinn::drive {

// Builds the scenario's network into `work_dir` with netconvert (plain XML, or a .net.xml
// rebuilt without junction-internal lanes, which avoids SUMO's looped-route assertion), and
// returns a copy whose net_file points at the result (a .sumocfg is used as it is). Throws
// alvinn::Error naming the input when netconvert refuses it.
Scenario convert_network(const Scenario& scenario, const std::string& work_dir);

// Generates a network with netgenerate into DIR/generated.net.xml and returns that path:
// `generator` "grid" (4 x 4 junctions, 200 m blocks) or "rand" (long edges, gentle angles,
// one lane), with netgenerate's --seed. Throws alvinn::Error naming `source` (what asked for
// it) when netgenerate fails.
std::string generate_network(const std::string& generator, std::uint64_t seed,
                             const std::string& dir, const std::string& source);

}  // namespace alvinn::drive
