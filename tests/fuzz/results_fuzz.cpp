// Fuzzes benchmark results files (tools/leaderboard/results.h) against the test-tiny suite:
// read_results never throws (a bad file is an entry with problems), so here any exception
// at all is a finding; an accepted entry's episodes, written again as a results file, must
// read back to the same entry (same episodes bit for bit, same totals).
#include "drive/suites/suite.h"
#include "tests/fuzz/fuzz_util.h"
#include "tools/leaderboard/results.h"

namespace {

const alvinn::drive::Suite& suite() {
  static const alvinn::drive::Suite s = alvinn::drive::resolve_suite("test-tiny-v1");
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace lb = alvinn::tools::leaderboard;
  const auto path = alvinn::fuzz::input_file("results.json", data, size);
  alvinn::fuzz::round_trip([&] {
    const lb::Entry e = lb::read_results(path.string(), suite());
    if (!e.accepted()) return;
    std::vector<alvinn::drive::EpisodeOutcome> outcomes;
    for (const auto& s : e.episodes) {
      alvinn::drive::EpisodeOutcome o;
      o.ok = s.ok;
      o.attempts = 1;
      o.result.metrics = s.metrics;
      outcomes.push_back(o);
    }
    const auto again_path = alvinn::fuzz::scratch() / "round-trip.json";
    std::ofstream(again_path, std::ios::binary | std::ios::trunc)
        << lb::results_json(suite(), e.who, outcomes, 1, e.created_utc);
    const lb::Entry again = lb::read_results(again_path.string(), suite());
    if (!again.accepted())
      alvinn::fuzz::round_trip_failed("rewritten entry rejected: " + again.problems.front());
    bool same = again.episodes.size() == e.episodes.size() && again.who.name == e.who.name &&
                again.who.model_hash == e.who.model_hash;
    for (std::size_t i = 0; same && i < e.episodes.size(); ++i)
      same = again.episodes[i].ok == e.episodes[i].ok &&
             alvinn::drive::same_metrics(again.episodes[i].metrics, e.episodes[i].metrics);
    if (!same || again.total.driving_score != e.total.driving_score)
      alvinn::fuzz::round_trip_failed("results entry");
  });
  return 0;
}
