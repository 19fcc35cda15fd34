#pragma once
// Small OpenStreetMap extracts that tests write themselves (OSM XML 0.6, as an export from
// openstreetmap.org looks): a town block with traffic signals and one-way streets, a
// motorway with on- and off-ramps beside a local road, and a race circuit, whose lanes SUMO's
// OSM type map opens to one vehicle class only ("vip").

#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace alvinn::drive::testing {

// Builds an OSM document from nodes at metric offsets (around 50 N, 8 E) and ways.
class OsmWriter {
 public:
  // Node `id` at (x, y) [m] east and north of the origin, with optional tags.
  void node(int id, double x_m, double y_m, std::map<std::string, std::string> tags = {}) {
    constexpr double kLat0 = 50.0, kLon0 = 8.0, kMetresPerDegree = 111320.0;
    const double lat = kLat0 + y_m / kMetresPerDegree;
    const double lon = kLon0 + x_m / (kMetresPerDegree * std::cos(kLat0 * M_PI / 180.0));
    char head[160];
    std::snprintf(head, sizeof head, "  <node id=\"%d\" version=\"1\" lat=\"%.7f\" lon=\"%.7f\">",
                  id, lat, lon);
    text_ += head + tag_text(tags) + "</node>\n";
  }
  // Way `id` through `refs`, with tags (highway=..., oneway=yes, lanes=N, ...).
  void way(int id, const std::vector<int>& refs, std::map<std::string, std::string> tags) {
    text_ += "  <way id=\"" + std::to_string(id) + "\" version=\"1\">";
    for (int r : refs) text_ += "<nd ref=\"" + std::to_string(r) + "\"/>";
    text_ += tag_text(tags) + "</way>\n";
  }
  std::string document() const {
    return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<osm version=\"0.6\" "
           "generator=\"alvinn tests\">\n" +
           text_ + "</osm>\n";
  }

 private:
  static std::string tag_text(const std::map<std::string, std::string>& tags) {
    std::string t;
    for (const auto& [k, v] : tags) t += "<tag k=\"" + k + "\" v=\"" + v + "\"/>";
    return t;
  }
  std::string text_;
};

// A 4 x 4 grid of streets 120 m apart: the outer ones secondary roads, the inner residential;
// one east-west street and one north-south avenue one-way; traffic signals at three crossings.
inline std::string osm_town() {
  OsmWriter w;
  constexpr int kN = 4;
  constexpr double kBlockM = 120;
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j < kN; ++j) {
      const bool signal = (i == 1 && j == 1) || (i == 2 && j == 2) || (i == 1 && j == 2);
      w.node(1 + i * kN + j, i * kBlockM, j * kBlockM,
             signal ? std::map<std::string, std::string>{{"highway", "traffic_signals"}}
                    : std::map<std::string, std::string>{});
    }
  }
  for (int j = 0; j < kN; ++j) {
    std::vector<int> refs;
    for (int i = 0; i < kN; ++i) refs.push_back(1 + i * kN + j);
    std::map<std::string, std::string> tags = {
        {"highway", j == 0 || j == kN - 1 ? "secondary" : "residential"},
        {"name", "Street " + std::to_string(j)}};
    if (j == 2) tags["oneway"] = "yes";
    w.way(100 + j, refs, tags);
  }
  for (int i = 0; i < kN; ++i) {
    std::vector<int> refs;
    for (int j = 0; j < kN; ++j) refs.push_back(1 + i * kN + j);
    std::map<std::string, std::string> tags = {
        {"highway", i == 0 || i == kN - 1 ? "secondary" : "residential"},
        {"name", "Avenue " + std::to_string(i)}};
    if (i == 1) tags["oneway"] = "yes";
    w.way(200 + i, refs, tags);
  }
  return w.document();
}

// Two 3 km carriageways of a two-lane motorway (eastbound at y = 0, westbound at y = 20),
// a two-way secondary road 300 m south, and four ramps between them (an off- and an
// on-ramp for each direction).
inline std::string osm_motorway() {
  OsmWriter w;
  std::vector<int> east, west, local;
  for (int k = 0; k < 16; ++k) {
    w.node(1 + k, k * 200.0, 0);
    east.push_back(1 + k);
    w.node(101 + k, k * 200.0, 20);
    west.insert(west.begin(), 101 + k);
    w.node(201 + k, k * 200.0, -300);
    local.push_back(201 + k);
  }
  const std::map<std::string, std::string> motorway = {
      {"highway", "motorway"}, {"oneway", "yes"}, {"lanes", "2"}};
  const std::map<std::string, std::string> ramp = {{"highway", "motorway_link"}, {"oneway", "yes"}};
  w.way(1, east, motorway);
  w.way(2, west, motorway);
  w.way(3, local, {{"highway", "secondary"}, {"name", "Local road"}});
  w.node(301, 1000, -120);
  w.way(4, {5, 301, 207}, ramp);  // eastbound off-ramp
  w.node(302, 1800, -120);
  w.way(5, {209, 302, 11}, ramp);  // eastbound on-ramp
  w.node(303, 2300, -150);
  w.way(6, {113, 303, 211}, ramp);  // westbound off-ramp
  w.node(304, 600, -150);
  w.way(7, {203, 304, 103}, ramp);  // westbound on-ramp
  return w.document();
}

// A one-way race circuit, an ellipse of 400 m by 250 m half-axes (highway=raceway, which
// SUMO's OSM type map opens to vehicle class "vip" only).
inline std::string osm_circuit() {
  OsmWriter w;
  std::vector<int> ring;
  constexpr int kPoints = 32;
  for (int k = 0; k < kPoints; ++k) {
    const double a = 2 * M_PI * k / kPoints;
    w.node(1 + k, 400 * std::cos(a), 250 * std::sin(a));
    ring.push_back(1 + k);
  }
  ring.push_back(1);
  w.way(100, ring, {{"highway", "raceway"}, {"oneway", "yes"}, {"name", "Ring"}});
  return w.document();
}

}  // namespace alvinn::drive::testing
