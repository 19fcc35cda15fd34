#pragma once
// Building SUMO networks with SUMO's own tools, in child processes (no libsumo, so safe
// before worker processes fork): netconvert for a scenario's network, netgenerate for the
// generated networks of the benchmark suites.

#include <cstdint>
#include <string>
#include <vector>

#include "drive/world/scenario.h"

namespace alvinn::drive {

// Builds the scenario's network into `work_dir` with netconvert (plain XML, an
// OpenStreetMap extract imported as import_osm() does, or a .net.xml rebuilt without
// junction-internal lanes, which avoids SUMO's looped-route assertion), and returns a copy
// whose net_file points at the result (a .sumocfg is used as it is). Throws alvinn::Error
// naming the input when it is empty or netconvert refuses it.
Scenario convert_network(const Scenario& scenario, const std::string& work_dir);

// netconvert's options for an OpenStreetMap import meant for driving, after SUMO's own
// documentation (OSM import, "recommended netconvert options"): SUMO's OSM type map, ramps
// guessed, clustered junctions joined, traffic lights guessed and joined, simple ones
// dropped, geometry simplified. Without input and output.
std::vector<std::string> osm_import_options();

// Imports OpenStreetMap file `osm_file` into SUMO network `out_file` (junction-internal
// lanes kept, as SUMO builds it); netconvert's messages go to `log_file`. Nothing is
// written at `out_file` unless the import succeeds. Throws alvinn::Error naming `osm_file`
// when it is empty or netconvert refuses it (with netconvert's last words).
void import_osm(const std::string& osm_file, const std::string& out_file,
                const std::string& log_file);

// Runs netgenerate with `argv` (starting with "netgenerate"; "-o OUT" is added) into a
// temporary that replaces `out` only when complete, its output in `log`. Throws
// alvinn::Error naming `source` with netgenerate's last words when it fails.
void run_netgenerate(std::vector<std::string> argv, const std::string& out,
                     const std::string& log, const std::string& source);

// Generates a network with netgenerate into DIR/generated.net.xml and returns that path:
// `generator` "grid" (4 x 4 junctions, 200 m blocks) or "rand" (long edges, gentle angles,
// one lane), with netgenerate's --seed. Throws alvinn::Error naming `source` (what asked for
// it) when netgenerate fails.
std::string generate_network(const std::string& generator, std::uint64_t seed,
                             const std::string& dir, const std::string& source);

}  // namespace alvinn::drive
