#pragma once
// Training input: the counted episodes of one or more dataset folders (e.g. every DAgger
// iteration of a run) as plain arrays, split into training and validation BY EPISODE.
// The split of an episode depends only on the seed and its "folder/file" key, so an
// episode keeps its side as later iterations add data (exception: when the draw leaves
// one side empty, the episode with the lowest/highest draw is moved there). Frames stay uint8
// (0..255); the trainer scales them. Deliberately independent of nets/ (an adapter lives outside).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "datasets/episode.h"

namespace alvinn::datasets {

// How samples are weighted over steering.
enum class Balance {
  kNone,                 // every sample weight 1
  kInverseBinFrequency,  // weight ∝ 1 / frequency of the expert bin (clipped), mean 1
};

// Options for load_training_data().
struct TrainingOptions {
  double validation_fraction = 0.2;  // share of episodes held out, in [0, 1)
  uint64_t split_seed = 1;           // seed of the episode split
  bool include_recovery = false;     // add the recovery views as samples
  bool mirror = false;               // add left-right mirrored copies (negated label)
  // With mirror: mirror the frames of junction turns too (commands left and right). In
  // right-hand traffic the two turns differ (a right turn is tight, ~7 m, a left one wide,
  // ~11 m), so a mirrored right turn teaches the left-turn command a tighter arc than the
  // left turns' own and the other way round; false keeps them out of the mirrored copies.
  bool mirror_turns = true;
  Balance balance = Balance::kNone;
  // Also weight by route command (Codevilla et al. 2018): each command present gets the same
  // total weight (its samples ∝ 1 / its frequency, clipped at max_weight), multiplied into the
  // bin weights; mean 1 over the set. Lane changes are ~7 % of a DAgger aggregate's frames.
  bool balance_commands = false;
  double max_weight = 10.0;  // clip of the inverse-frequency weights
};

// Samples of one split. Frame i is `frame_bytes()` bytes at frames.data() + i *
// frame_bytes(), rows x cols x channels row-major, row 0 at the top.
struct SampleSet {
  int rows = 30, cols = 32, channels = 1;
  std::vector<uint8_t> frames;
  std::vector<double> curvature_per_m;  // expert label [1/m]
  std::vector<int32_t> bin;             // expert target bin
  std::vector<float> weight;            // sample weight (mean 1 over the set)
  std::vector<int32_t> episode;         // index into TrainingData::episodes
  std::vector<uint8_t> command;         // route command (kCommand*, episode.h); follow-lane
                                        // for episodes recorded without commands

  // Number of samples.
  size_t size() const { return curvature_per_m.size(); }
  // Bytes per frame (the stride between frames).
  size_t frame_bytes() const { return size_t(rows) * cols * channels; }
  // Pointer to frame i; i < size().
  const uint8_t* frame(size_t i) const { return frames.data() + i * frame_bytes(); }
  // Weighted mean of the labels [1/m] (ALVINN kept this near straight ahead).
  double mean_curvature_per_m() const;
};

// The loaded input of one training run.
struct TrainingData {
  SampleSet train, validation;
  std::vector<std::string> episodes;        // "folder/file" of each loaded episode
  std::vector<bool> episode_is_validation;  // same order
  BinLayout bins;                           // common to every episode
};

// Loads every counted episode of `dataset_dirs`, each checked against its manifest entry
// first (size and hash: it is the file that was counted) and after reading (steps, scenario,
// seed). Throws alvinn::Error naming the file for an unreadable or unfit manifest or
// episode (labels not finite or out of range included, episode.h), a file that is not the
// one counted, or episodes whose frame geometry or bin layout differ from the first one.
TrainingData load_training_data(const std::vector<std::filesystem::path>& dataset_dirs,
                                const TrainingOptions& options);

// The route command of a left-right mirrored frame: left and right swap, the rest stay.
uint8_t mirrored_command(uint8_t command);

// True when the episode with `key` ("folder/file") belongs to the validation split.
bool is_validation_episode(const std::string& key, uint64_t seed, double fraction);

// A sampling order of `set.size()` indices drawn with probability ∝ weight (with
// replacement), seeded; for trainers that cannot use weights in the loss.
std::vector<size_t> weighted_order(const SampleSet& set, uint64_t seed);

}  // namespace alvinn::datasets
