// Worker processes with a small fake episode (no SUMO): ordering, retries, dead workers.
#include "drive/episodes/workers.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <optional>
#include <utility>
#include <vector>

#include "common/error.h"

namespace alvinn::drive {
namespace {

EpisodeResult fake(int index, std::uint64_t seed) {
  EpisodeResult r;
  r.metrics.distance_m = 100.0 * index + 0.1 * static_cast<double>(seed);
  r.metrics.elapsed_s = 1.0 / 3.0;  // not exactly representable in decimal
  r.metrics.steps = index;
  r.end_reason = "distance";
  r.policy = "fake";
  r.trajectory.push_back({0.1, 1.0 / 7.0, 2, 3, 4, 5, 6, 7, Driver::kExpert, index % 2 == 1});
  return r;
}

TEST(Workers, ResultsComeBackInOrderAndExactlyWhateverTheWorkerCount) {
  const std::vector<std::uint64_t> seeds = {10, 11, 12, 13, 14};
  const EpisodeFn fn = [](int i, std::uint64_t s, int) {
    usleep(static_cast<useconds_t>((5 - i) * 20000));  // later episodes finish first
    return fake(i, s);
  };
  const auto one = run_in_workers(seeds, 1, fn);
  const auto three = run_in_workers(seeds, 3, fn);
  ASSERT_EQ(one.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_TRUE(one[i].ok);
    EXPECT_EQ(one[i].attempts, 1);
    EXPECT_EQ(one[i].index, i);
    EXPECT_EQ(one[i].result.metrics.distance_m, fake(i, seeds[i]).metrics.distance_m);
    EXPECT_EQ(one[i].result.metrics.elapsed_s, 1.0 / 3.0);
    EXPECT_EQ(one[i].result.trajectory[0].x_m, 1.0 / 7.0);
    EXPECT_EQ(episode_result_to_json(one[i].result), episode_result_to_json(three[i].result));
  }
}

TEST(Workers, AWorkerKilledMidEpisodeIsRecordedAndRetriedOnce) {
  const EpisodeFn fn = [](int i, std::uint64_t s, int attempt) {
    if (i == 1 && attempt == 0) raise(SIGKILL);
    return fake(i, s);
  };
  int progress_calls = 0;
  const auto out = run_in_workers({1, 2, 3}, 2, fn, [&](const EpisodeOutcome&, int, int total) {
    ++progress_calls;
    EXPECT_EQ(total, 3);
  });
  EXPECT_EQ(progress_calls, 3);
  ASSERT_TRUE(out[1].ok);
  EXPECT_EQ(out[1].attempts, 2);
  ASSERT_EQ(out[1].failures.size(), 1u);
  EXPECT_NE(out[1].failures[0].find("killed by signal 9"), std::string::npos) << out[1].failures[0];
  EXPECT_EQ(out[0].attempts, 1);
  EXPECT_TRUE(out[2].ok);
}

TEST(Workers, AnEpisodeThatDiesTwiceIsAFailureAndTheRunGoesOn) {
  const EpisodeFn fn = [](int i, std::uint64_t s, int) {
    if (i == 0) std::abort();  // as SUMO's assertion does
    return fake(i, s);
  };
  const auto out = run_in_workers({1, 2}, 1, fn);
  EXPECT_FALSE(out[0].ok);
  EXPECT_EQ(out[0].attempts, 2);
  ASSERT_EQ(out[0].failures.size(), 2u);
  EXPECT_NE(out[0].failures[1].find("signal 6"), std::string::npos) << out[0].failures[1];
  EXPECT_TRUE(out[1].ok);
}

TEST(Workers, BadInputStopsTheRunWithTheError) {
  const EpisodeFn fn = [](int i, std::uint64_t s, int) -> EpisodeResult {
    if (i == 2) throw Error("scenario.toml", "ego route edge 'x' does not exist");
    usleep(200000);
    return fake(i, s);
  };
  try {
    run_in_workers({1, 2, 3, 4}, 2, fn);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.toml: ego route edge"), std::string::npos);
  }
}

TEST(Workers, ExitStatusIsDescribed) {
  EXPECT_EQ(describe_exit_status(3 << 8), "exited with status 3");
}

// A source that hands out episodes in its own order (as rank 0's queue does) and is served
// while the episodes run.
class ListSource final : public EpisodeSource {
 public:
  explicit ListSource(std::vector<int> order) : order_(std::move(order)) {}
  std::optional<std::pair<int, std::uint64_t>> take() override {
    ++takes;
    if (next_ >= order_.size()) return std::nullopt;
    const int i = order_[next_++];
    return std::make_pair(i, std::uint64_t{100} + static_cast<std::uint64_t>(i));
  }
  int serve_every_ms() const override { return 1; }
  void serve() override { ++serves; }
  int takes = 0, serves = 0;

 private:
  std::vector<int> order_;
  std::size_t next_ = 0;
};

TEST(Workers, ASourceHandsOutEpisodesInItsOrderAndIsServedMeanwhile) {
  const EpisodeFn fn = [](int i, std::uint64_t s, int attempt) {
    if (i == 7 && attempt == 0) raise(SIGKILL);  // retried here, not taken again
    usleep(30000);
    return fake(i, s);
  };
  ListSource source({7, 2, 5});
  std::vector<int> seen;
  const auto out = run_from_source(
      source, 2, fn,
      [&](const EpisodeOutcome& o, int done, int total) {
        seen.push_back(o.index);
        EXPECT_EQ(done, static_cast<int>(seen.size()));
        EXPECT_EQ(total, 9);
      },
      9);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(seen.size(), 3u);
  EXPECT_EQ(source.takes, 4);  // three episodes and the "no more"
  EXPECT_GT(source.serves, 0);
  for (const EpisodeOutcome& o : out) {
    ASSERT_TRUE(o.ok) << o.index;
    EXPECT_EQ(o.seed, 100u + static_cast<std::uint64_t>(o.index));
    EXPECT_EQ(episode_result_to_json(o.result), episode_result_to_json(fake(o.index, o.seed)));
    EXPECT_EQ(o.attempts, o.index == 7 ? 2 : 1) << o.index;
  }
}

}  // namespace
}  // namespace alvinn::drive
