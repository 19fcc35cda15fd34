#include "drive/world/generated_networks.h"

#include <algorithm>
#include <filesystem>
#include <random>
#include <set>

#include "common/error.h"
#include "common/text_file.h"
#include "drive/world/network_build.h"
#include "drive/world/subprocess.h"

namespace fs = std::filesystem;

namespace alvinn::drive {
namespace {

constexpr const char* kFamilies[] = {"grid", "spider", "random"};
constexpr int kMaxLanes = 4;

// Whole decimal digits only (no sign, no spaces), at most 15 of them.
bool parse_digits(const std::string& text, std::uint64_t& out) {
  if (text.empty() || text.size() > 15 || text.find_first_not_of("0123456789") != std::string::npos)
    return false;
  out = std::stoull(text);
  return true;
}

// The generator's arguments for the spec (the seed picks the size and the geometry).
std::vector<std::string> netgenerate_args(const GeneratedSpec& spec) {
  std::mt19937_64 rng(spec.seed * 0x9E3779B97F4A7C15ull + 0x6E7ull);
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  std::vector<std::string> a = {"netgenerate",
                                "--seed",
                                std::to_string(spec.seed % 2147483647u),
                                "--no-turnarounds",
                                "true",
                                "--no-warnings",
                                "true",
                                "--default.lanenumber",
                                std::to_string(spec.lanes)};
  if (spec.family == "grid") {
    // 4-6 x 3-5 junctions, blocks of 120-220 m: every junction a crossing or a T.
    a.insert(a.end(),
             {"--grid", "--grid.x-number", std::to_string(pick(4, 6)), "--grid.y-number",
              std::to_string(pick(3, 5)), "--grid.x-length", std::to_string(pick(12, 22) * 10),
              "--grid.y-length", std::to_string(pick(12, 22) * 10)});
  } else if (spec.family == "spider") {
    // 5-8 arms, 3-5 rings 90-150 m apart; the hub (where all arms meet) left out.
    a.insert(a.end(),
             {"--spider", "--spider.arm-number", std::to_string(pick(5, 8)),
              "--spider.circle-number", std::to_string(pick(3, 5)), "--spider.space-radius",
              std::to_string(pick(9, 15) * 10), "--spider.omit-center", "true"});
  } else {
    // Long edges and no sharp angles between them, big enough for long routes.
    a.insert(a.end(),
             {"--rand", "--rand.iterations", std::to_string(pick(60, 120)), "--rand.min-distance",
              "120", "--rand.max-distance", "250", "--rand.min-angle", "60"});
  }
  return a;
}

// The value of attribute `name` in the XML tag `tag` ("" when absent).
std::string attribute(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const auto at = tag.find(key);
  if (at == std::string::npos) return "";
  const auto begin = at + key.size(), end = tag.find('"', begin);
  return end == std::string::npos ? "" : tag.substr(begin, end - begin);
}

// Junctions of a network file where three or more edges come in, in file order.
std::vector<std::string> crossings(const std::string& net_file) {
  const std::string text = read_text_file(net_file, std::size_t{256} << 20);
  std::vector<std::string> out;
  for (std::size_t at = text.find("<junction "); at != std::string::npos;
       at = text.find("<junction ", at + 1)) {
    const std::string tag = text.substr(at, text.find('>', at) - at);
    const std::string id = attribute(tag, "id"), type = attribute(tag, "type");
    if (id.empty() || id[0] == ':' || type == "internal" || type == "dead_end") continue;
    std::set<std::string> edges;
    const std::string lanes = attribute(tag, "incLanes");
    for (std::size_t b = 0; b < lanes.size();) {
      std::size_t e = lanes.find(' ', b);
      if (e == std::string::npos) e = lanes.size();
      const std::string lane = lanes.substr(b, e - b);
      if (!lane.empty()) edges.insert(lane.substr(0, lane.rfind('_')));
      b = e + 1;
    }
    if (edges.size() >= 3) out.push_back(id);
  }
  return out;
}

}  // namespace

std::vector<GeneratedFamily> generated_families() {
  return {
      {"grid:SEED", "netgenerate grid, 4-6 x 3-5 junctions, 120-220 m blocks"},
      {"spider:SEED", "netgenerate spider web, 5-8 arms, 3-5 rings"},
      {"random:SEED", "netgenerate random network, 120-250 m edges"},
  };
}

bool parse_generated_name(const std::string& name, GeneratedSpec& out) {
  const auto colon = name.find(':');
  if (colon == std::string::npos) return false;
  const std::string family = name.substr(0, colon);
  if (std::find(std::begin(kFamilies), std::end(kFamilies), family) == std::end(kFamilies))
    return false;
  const std::string usage = "expected " + family + ":SEED[:lanes=1.." + std::to_string(kMaxLanes) +
                            "][:signals=0|1] with SEED a whole number";
  GeneratedSpec spec;
  spec.family = family;
  std::vector<std::string> parts;
  for (std::size_t at = colon + 1;;) {
    const std::size_t end = name.find(':', at);
    parts.push_back(name.substr(at, end == std::string::npos ? std::string::npos : end - at));
    if (end == std::string::npos) break;
    at = end + 1;
  }
  if (!parse_digits(parts[0], spec.seed)) throw Error(name, usage);
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::string& p = parts[i];
    std::uint64_t v = 0;
    if (p.starts_with("lanes=") && parse_digits(p.substr(6), v) && v >= 1 && v <= kMaxLanes) {
      spec.lanes = static_cast<int>(v);
    } else if (p == "signals=0" || p == "signals=1") {
      spec.signals = p == "signals=1";
    } else {
      throw Error(name, "'" + p + "': " + usage);
    }
  }
  out = spec;
  return true;
}

std::string generated_scenario_name(const GeneratedSpec& spec) {
  std::string name = spec.family + "-" + std::to_string(spec.seed);
  if (spec.lanes != 2) name += "-lanes" + std::to_string(spec.lanes);
  if (!spec.signals) name += "-nosignals";
  return name;
}

std::string generate_family_network(const GeneratedSpec& spec, const std::string& dir,
                                    const std::string& source) {
  fs::create_directories(dir);
  const std::string name = generated_scenario_name(spec);
  const std::string out = (fs::path(dir) / (name + ".gen.net.xml")).string();
  if (fs::is_regular_file(out)) return out;  // made by an earlier step of this command
  const std::string log = (fs::path(dir) / (name + ".netgenerate.log")).string();
  const std::vector<std::string> argv = netgenerate_args(spec);
  if (!spec.signals) {
    run_netgenerate(argv, out, log, source);
    return out;
  }
  // Signals on about half the crossings (at least one), picked with the seed; netgenerate
  // with the same seed makes the same network again, this time with those lights.
  const std::string plain = (fs::path(dir) / (name + ".plain.net.xml")).string();
  run_netgenerate(argv, plain, log, source);
  const std::vector<std::string> all = crossings(plain);
  std::mt19937_64 rng(spec.seed * 0xBF58476D1CE4E5B9ull + 0x715ull);
  std::string lights;
  for (const auto& j : all) {
    if (std::uniform_int_distribution<int>(0, 1)(rng) == 1)
      lights += (lights.empty() ? "" : ",") + j;
  }
  if (lights.empty() && !all.empty()) lights = all[all.size() / 2];
  std::vector<std::string> with = argv;
  if (!lights.empty()) with.insert(with.end(), {"--tls.set", lights});
  run_netgenerate(with, out, log, source);
  std::error_code ec;
  fs::remove(plain, ec);
  return out;
}

Scenario prepare_generated_scenario(const GeneratedSpec& spec, const std::string& work_dir) {
  const std::string name = generated_scenario_name(spec);
  const std::string source = spec.family + ":" + std::to_string(spec.seed);
  const std::string net =
      generate_family_network(spec, (fs::path(work_dir) / ("gen_" + name)).string(), source);
  Scenario s = scenario_for_net(net, 30, spec.seed);
  s.name = name;
  s.description = "generated " + spec.family + " network, seed " + std::to_string(spec.seed);
  s.fingerprint = scenario_fingerprint(s);
  // Errors name what the user typed: the generated file is gone when they read them.
  s.source_file = source;
  return convert_network(s, (fs::path(work_dir) / ("net_" + name)).string());
}

}  // namespace alvinn::drive
