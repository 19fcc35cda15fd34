#pragma once
// The generated scenario families, addressed by name and seed: "grid:SEED", "spider:SEED",
// "random:SEED", each optionally ":lanes=K" (1..4 lanes per direction, default 2) and
// ":signals=0" (no traffic lights; by default about half the junctions where three or more
// roads meet get one). The network is made with netgenerate at run time (the seed picks its
// size and geometry, the junctions with signals, and for random its layout), then converted
// like any scenario network. Needs no libsumo (safe before fork).

#include <cstdint>
#include <string>
#include <vector>

#include "drive/world/scenario.h"

namespace alvinn::drive {

// One member of a family.
struct GeneratedSpec {
  std::string family;      // "grid", "spider" or "random"
  std::uint64_t seed = 1;  // netgenerate's --seed and every choice above
  int lanes = 2;           // lanes per direction
  bool signals = true;     // traffic lights on some junctions
};

// A family as `alvinn scenarios` lists it.
struct GeneratedFamily {
  std::string syntax;       // "grid:SEED"
  std::string description;  // one line
};
std::vector<GeneratedFamily> generated_families();

// True if `name` starts with a family's prefix ("grid:"); then `out` is its spec. Throws
// alvinn::Error naming `name` when the rest is malformed (a bad seed, an unknown or
// out-of-range option).
bool parse_generated_name(const std::string& name, GeneratedSpec& out);

// The scenario's plain name: "grid-7" or "spider-3-lanes3-nosignals".
std::string generated_scenario_name(const GeneratedSpec& spec);

// Writes the spec's network into DIR/NAME.gen.net.xml with netgenerate (a second run adds
// the signals), reusing a complete one already there; returns its path. Throws
// alvinn::Error naming `source` when netgenerate fails.
std::string generate_family_network(const GeneratedSpec& spec, const std::string& dir,
                                    const std::string& source);

// The scenario of a spec ready to drive: its network generated and converted under
// WORK/net_NAME, 30 vehicles of traffic, 2 km episodes, a planned route. Throws
// alvinn::Error like generate_family_network.
Scenario prepare_generated_scenario(const GeneratedSpec& spec, const std::string& work_dir);

}  // namespace alvinn::drive
