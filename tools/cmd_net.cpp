// `alvinn net`: brings a road network in. With --osm, imports an OpenStreetMap extract into
// a SUMO network (netconvert with SUMO's OSM type map and its recommended options for
// driving: drive/world/network_build.h); with --net, reads a .net.xml or .sumocfg as it
// is. Either way it loads the network in SUMO and prints what it holds (km of road,
// junctions, traffic lights, lanes by vehicle class) and the class the ego would drive as.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "common/error.h"
#include "drive/world/network_build.h"
#include "drive/world/network_summary.h"
#include "drive/world/route_planner.h"
#include "drive/world/scenario.h"
#include "drive/world/world.h"
#include "tools/cli_options.h"
#include "tools/commands.h"
#include "tools/scratch_dir.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

struct NetArgs {
  std::string osm;
  std::string net;
  std::string out;
  std::string vclass;
};

void run_net(const NetArgs& a) {
  if (a.osm.empty() == a.net.empty()) {
    throw Error("alvinn net", "give either --osm FILE.osm (with --out) or --net FILE");
  }
  std::string net = a.net;
  if (!a.osm.empty()) {
    if (a.out.empty()) throw Error("alvinn net", "--out: the network file to write is required");
    if (!a.out.ends_with(".net.xml")) {
      throw Error(a.out, "--out: a SUMO network's name ends in .net.xml");
    }
    ScratchDir work("net");
    drive::import_osm(a.osm, a.out, (fs::path(work.path()) / "netconvert.log").string());
    std::printf("wrote %s from %s\n", a.out.c_str(), a.osm.c_str());
    net = a.out;
  } else if (!a.out.empty()) {
    throw Error("alvinn net", "--out goes with --osm (a --net file is read as it is)");
  }
  drive::Scenario s = drive::scenario_for_net(net, 0, 1);
  if (!s.osm_file.empty()) throw Error(net, "an OpenStreetMap file goes with --osm, not --net");
  s.ego_vclass = a.vclass;
  {
    drive::WorldOptions o;
    o.for_ego = false;
    const drive::World world(s, o);
    std::printf("%s",
                drive::describe_network(drive::summarize_network(world.road_network())).c_str());
  }
  // The class the ego would drive as (or why it could not drive here).
  try {
    const drive::World world(s, drive::WorldOptions{});
    std::printf("ego: vehicle class %s, %zu edges open to it\n", world.ego_vclass().c_str(),
                world.graph().edge_ids().size());
  } catch (const Error& e) {
    std::printf("ego: cannot drive here: %s\n", e.what());
    exit_code() = 1;
  }
}

}  // namespace

void register_net(CLI::App& app) {
  auto args = std::make_shared<NetArgs>();
  CLI::App* cmd = app.add_subcommand(
      "net", "Import an OpenStreetMap extract into a SUMO network, or describe a network");
  cmd->add_option("--osm", args->osm,
                  "OpenStreetMap file to import (netconvert with SUMO's OSM type map and "
                  "recommended options)");
  add_out_option(cmd, args->out, "The SUMO network to write (NET.net.xml), with --osm", false);
  cmd->add_option("--net", args->net, "Describe this .net.xml or .sumocfg instead");
  cmd->add_option("--vclass", args->vclass,
                  "The ego's vehicle class to check (default: passenger, or the network's only "
                  "class)");
  cmd->callback([args]() { run_net(*args); });
}

}  // namespace alvinn::tools
