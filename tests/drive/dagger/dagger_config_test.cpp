// DAgger experiment configs: defaults, round trip through TOML, every problem reported at
// once, and the beta schedules.
#include "drive/dagger/dagger_config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/error.h"

namespace alvinn::drive {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_dagger_config(text, "bad.toml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(DaggerConfig, EmptyTextGivesTheValidDefaults) {
  const DaggerConfig c = parse_dagger_config("", "empty.toml");
  EXPECT_TRUE(dagger_config_problems(c).empty());
  EXPECT_EQ(c.learner, "cnn:K=6");
  EXPECT_EQ(c.episodes_per_iteration, 2);
  EXPECT_EQ(c.mlp, "mlp:K=6,B=6");
  EXPECT_EQ(c.bins, "turns");
  EXPECT_TRUE(c.mirror);
  EXPECT_FALSE(c.mirror_turns);
  EXPECT_EQ(c.beta.kind, BetaKind::kIndicator);
  EXPECT_FALSE(c.train_scenarios.empty());
}

TEST(DaggerConfig, TomlRoundTripKeepsEveryValue) {
  DaggerConfig c;
  c.seed = 77;
  c.workers = 3;
  c.train_scenarios = {"oval", "a \"quoted\" file.toml"};
  c.heldout_scenarios = {};
  c.episodes_per_iteration = 5;
  c.episode_length_m = 321.5;
  c.iterations = 7;
  c.beta.kind = BetaKind::kExponential;
  c.beta.p = 0.25;
  c.warm_start = false;
  c.stop_disagreement = 0.05;
  c.learner = "mlp:H=8";
  c.bins = "junction";
  c.mlp = "";
  c.learning_rate = 2.5e-4;
  c.balance = true;
  c.pixel_normalisation = true;
  c.mlp_pixel_normalisation = false;
  c.recovery.shift_m = {-1.0, 0.0, 1.0};
  c.recovery.yaw_deg = {3.0, -4.0, 0.5};
  c.baseline_bc = false;
  const DaggerConfig r = parse_dagger_config(dagger_config_to_toml(c), "round.toml");
  EXPECT_EQ(dagger_config_to_toml(r), dagger_config_to_toml(c));
  EXPECT_EQ(r.train_scenarios, c.train_scenarios);
  EXPECT_TRUE(r.heldout_scenarios.empty());
  EXPECT_EQ(r.recovery.yaw_deg, c.recovery.yaw_deg);
  EXPECT_DOUBLE_EQ(r.learning_rate, 2.5e-4);
  EXPECT_EQ(r.beta.kind, BetaKind::kExponential);
  EXPECT_TRUE(r.pixel_normalisation);
  EXPECT_FALSE(r.mlp_pixel_normalisation);
  EXPECT_EQ(r.bins, "junction");
}

TEST(DaggerConfig, WrittenInTheShortestFormThatReadsBackTheSame) {
  DaggerConfig c;
  c.validation_fraction = 0.2;
  c.mlp_learning_rate = 0.003;
  c.recovery.shift_m = {-0.6, 0.6};
  c.learning_rate = 1.0 / 3.0;  // needs all 17 digits
  const std::string toml = dagger_config_to_toml(c);
  EXPECT_NE(toml.find("validation_fraction = 0.2\n"), std::string::npos) << toml;
  EXPECT_NE(toml.find("mlp_learning_rate = 0.003\n"), std::string::npos) << toml;
  EXPECT_NE(toml.find("shift_m = [-0.6, 0.6]\n"), std::string::npos) << toml;
  EXPECT_EQ(parse_dagger_config(toml, "short.toml").learning_rate, c.learning_rate);
  // --print-config's text, every key with its help, reads back to the same config too.
  const std::string help = dagger_config_to_toml(c, /*with_help=*/true);
  EXPECT_NE(help.find("# episode worker processes\nworkers = 2\n"), std::string::npos) << help;
  EXPECT_EQ(dagger_config_to_toml(parse_dagger_config(help, "help.toml")), toml);
}

TEST(DaggerConfig, BadConfigListsEveryProblemAtOnce) {
  const std::string msg = error_of(
      "[run]\nworkers = 0\ncolour = 'red'\n"
      "[dagger]\nbeta = 'sometimes'\niterations = 'four'\n"
      "[training]\nepochs = 0\nbins = 'wiggly'\n"
      "[recovery]\nshift_m = [0.5]\nyaw_deg = [1.0, 2.0]\n"
      "[extras]\n");
  EXPECT_NE(msg.find("bad.toml"), std::string::npos) << msg;
  for (const char* p :
       {"run.workers", "unknown key 'run.colour'", "dagger.beta", "dagger.iterations",
        "training.epochs", "training.bins 'wiggly'", "same length", "unknown section 'extras'"}) {
    EXPECT_NE(msg.find(p), std::string::npos) << "missing '" << p << "' in: " << msg;
  }
}

TEST(DaggerConfig, EveryNamedBinLayoutIsAcceptedAndNamedInTheError) {
  for (const char* name : {"default", "junction", "turns"}) {
    const DaggerConfig c =
        parse_dagger_config(std::string("[training]\nbins = '") + name + "'\n", "bins.toml");
    EXPECT_EQ(c.bins, name);
    EXPECT_TRUE(dagger_config_problems(c).empty()) << name;
  }
  const std::string msg = error_of("[training]\nbins = 'tight'\n");
  EXPECT_NE(msg.find("expected default, junction or turns"), std::string::npos) << msg;
}

TEST(DaggerConfig, ScenarioBothTrainedAndHeldOutIsRejected) {
  const std::string msg = error_of("[scenarios]\ntrain = ['oval']\nheldout = ['oval']\n");
  EXPECT_NE(msg.find("both trained on and held out"), std::string::npos) << msg;
}

TEST(DaggerConfig, SameTrackInAnotherLaneIsStillHeldOut) {
  const std::string msg = error_of("[scenarios]\ntrain = ['oval:lane=1']\nheldout = ['oval']\n");
  EXPECT_NE(msg.find("both trained on and held out"), std::string::npos) << msg;
}

TEST(DaggerConfig, ScenarioLaneChoiceIsParsedAndChecked) {
  EXPECT_EQ(parse_scenario_choice("oval").lane, -1);
  const ScenarioChoice c = parse_scenario_choice("tracks/my.toml:lane=2");
  EXPECT_EQ(c.scenario, "tracks/my.toml");
  EXPECT_EQ(c.lane, 2);
  EXPECT_EQ(parse_scenario_choice("oval:lane=x").lane, -2);
  const std::string msg = error_of("[scenarios]\ntrain = ['oval:lane=', 'country:lane=-1']\n");
  EXPECT_NE(msg.find("'oval:lane='"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'country:lane=-1'"), std::string::npos) << msg;
  EXPECT_TRUE(dagger_config_problems(
                  parse_dagger_config("[scenarios]\ntrain = ['oval', 'oval:lane=1']\n", "ok.toml"))
                  .empty());
}

TEST(DaggerConfig, MalformedTomlNamesTheLine) {
  const std::string msg = error_of("[run]\nseed = \n");
  EXPECT_NE(msg.find("line 2"), std::string::npos) << msg;
}

TEST(DaggerConfig, MissingFileIsAnError) {
  EXPECT_THROW(load_dagger_config("/nonexistent/dagger.toml"), Error);
}

TEST(BetaSchedule, IndicatorExponentialAndLinear) {
  BetaSchedule s;
  EXPECT_EQ(beta_at(s, 0), 1.0);
  EXPECT_EQ(beta_at(s, 1), 0.0);
  EXPECT_EQ(beta_at(s, 5), 0.0);
  s.kind = BetaKind::kExponential;
  s.p = 0.5;
  EXPECT_EQ(beta_at(s, 0), 1.0);
  EXPECT_DOUBLE_EQ(beta_at(s, 1), 0.5);
  EXPECT_DOUBLE_EQ(beta_at(s, 3), 0.125);
  s.kind = BetaKind::kLinear;
  s.iterations_to_zero = 4;
  EXPECT_DOUBLE_EQ(beta_at(s, 1), 0.75);
  EXPECT_DOUBLE_EQ(beta_at(s, 4), 0.0);
  EXPECT_DOUBLE_EQ(beta_at(s, 9), 0.0);
}

}  // namespace
}  // namespace alvinn::drive

namespace alvinn::drive {
namespace {

// Held-out sets (issue 16): named sets, in their order, each reported on its own.

TEST(HeldoutSets, TheDefaultsAreTheSetsDocsHeldoutRegistered) {
  const DaggerConfig c = parse_dagger_config("", "empty.toml");
  const std::vector<HeldoutSet> sets = heldout_sets_of(c);
  ASSERT_EQ(sets.size(), 3u);
  EXPECT_EQ(sets[0].name, "track");
  EXPECT_EQ(sets[0].scenarios, std::vector<std::string>{"boulevard"});
  EXPECT_EQ(sets[1].name, "seeds");
  EXPECT_EQ(sets[1].scenarios,
            (std::vector<std::string>{"grid:101", "grid:102", "grid:103", "grid:104", "grid:105",
                                      "random:101", "random:102", "random:103", "random:104",
                                      "random:105"}));
  EXPECT_EQ(sets[2].name, "family");
  EXPECT_EQ(sets[2].scenarios, (std::vector<std::string>{"spider:101", "spider:102", "spider:103",
                                                         "spider:104", "spider:105"}));
  // docs/HELDOUT.md: no held-out seed below 100, and the family is never trained on.
  for (const auto& set : sets) {
    for (const auto& s : set.scenarios) {
      for (const auto& t : c.train_scenarios) EXPECT_NE(s, t);
      const auto colon = s.find(':');
      if (colon != std::string::npos) {
        EXPECT_GE(std::stoi(s.substr(colon + 1)), 100) << s;
      }
    }
  }
  for (const auto& t : c.train_scenarios) EXPECT_EQ(t.rfind("spider", 0), std::string::npos) << t;
}

TEST(HeldoutSets, ReadInTheirOrderAndWrittenBackTheSame) {
  const std::string text =
      "[scenarios]\ntrain = ['oval']\n"
      "[[heldout]]\nname = 'zeta'\nscenarios = ['grid:201', 'random:202']\n"
      "[[heldout]]\nname = 'alpha'\nscenarios = ['boulevard']\n";
  const DaggerConfig c = parse_dagger_config(text, "sets.toml");
  ASSERT_EQ(c.heldout_sets.size(), 2u);
  EXPECT_EQ(c.heldout_sets[0].name, "zeta");  // the file's order, not sorted
  EXPECT_EQ(c.heldout_sets[0].scenarios, (std::vector<std::string>{"grid:201", "random:202"}));
  EXPECT_EQ(c.heldout_sets[1].name, "alpha");
  const std::string toml = dagger_config_to_toml(c);
  const DaggerConfig r = parse_dagger_config(toml, "round.toml");
  EXPECT_EQ(dagger_config_to_toml(r), toml);
  ASSERT_EQ(heldout_sets_of(r).size(), 2u);
  EXPECT_EQ(heldout_sets_of(r)[1].scenarios, std::vector<std::string>{"boulevard"});
  // --print-config's text too.
  EXPECT_EQ(dagger_config_to_toml(parse_dagger_config(dagger_config_to_toml(c, true), "h.toml")),
            toml);
}

TEST(HeldoutSets, TheOlderListStillParsesAsOneSet) {
  const DaggerConfig one =
      parse_dagger_config("[scenarios]\ntrain = ['oval']\nheldout = ['boulevard']\n", "old.toml");
  const auto sets = heldout_sets_of(one);
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].name, "heldout");
  EXPECT_EQ(sets[0].scenarios, std::vector<std::string>{"boulevard"});
  // An empty list means no held-out scenarios, as before (not the default sets).
  const DaggerConfig none =
      parse_dagger_config("[scenarios]\ntrain = ['oval']\nheldout = []\n", "old.toml");
  EXPECT_TRUE(heldout_sets_of(none).empty());
  // Both round-trip.
  for (const DaggerConfig* c : {&one, &none}) {
    const DaggerConfig r = parse_dagger_config(dagger_config_to_toml(*c), "round.toml");
    EXPECT_EQ(heldout_sets_of(r).size(), heldout_sets_of(*c).size());
    EXPECT_EQ(dagger_config_to_toml(r), dagger_config_to_toml(*c));
  }
}

TEST(HeldoutSets, BadSetsAreOneErrorNamingTheFileWithEveryProblem) {
  const std::string msg = error_of(
      "[scenarios]\ntrain = ['oval', 'grid:1']\nheldout = ['boulevard']\n"
      "[[heldout]]\nname = 'a|b'\nscenarios = ['grid:1']\n"
      "[[heldout]]\nname = 'seeds'\nscenarios = ['random:101', 7]\ncolour = 'red'\n"
      "[[heldout]]\nscenarios = ['random:101']\n"
      "[[heldout]]\nname = 'empty'\nscenarios = []\n"
      "[[heldout]]\nname = 'seeds'\nscenarios = ['spider:101', 'boulevard:lane=x']\n");
  EXPECT_EQ(msg.rfind("bad.toml", 0), 0u) << msg;
  for (const char* p : {"scenarios.heldout and [[heldout]] both give held-out scenarios",
                        "heldout set 'a|b': a name is",
                        "scenario 'grid:1' is both trained on and held out",
                        "heldout[1].scenarios: expected an array of scenario names",
                        "unknown key 'heldout[1].colour'", "heldout[2].name: expected a string",
                        "held-out scenario 'random:101' is in two held-out sets",
                        "heldout set 'empty' names no scenario", "heldout set 'seeds' is given twice",
                        "scenario 'boulevard:lane=x': expected NAME or NAME:lane=N"}) {
    EXPECT_NE(msg.find(p), std::string::npos) << "missing '" << p << "' in: " << msg;
  }
  const std::string not_tables = error_of("[scenarios]\ntrain = ['oval']\nheldout2 = 1\n"
                                          "[heldout]\nseeds = ['grid:101']\n");
  EXPECT_NE(not_tables.find("heldout: expected [[heldout]] tables"), std::string::npos)
      << not_tables;
}

TEST(HeldoutSets, TrainingThreadsAreAFixedKeyDefaultingToTwo) {
  EXPECT_EQ(parse_dagger_config("", "e.toml").train_threads, 2);
  EXPECT_EQ(parse_dagger_config("[training]\nthreads = 1\n", "e.toml").train_threads, 1);
  EXPECT_NE(error_of("[training]\nthreads = 0\n").find("training.threads"), std::string::npos);
}

}  // namespace
}  // namespace alvinn::drive
