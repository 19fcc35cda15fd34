#include "datasets/training_data.h"

#include <algorithm>
#include <map>
#include <random>

#include "common/error.h"
#include "common/hash.h"
#include "datasets/episode_file.h"
#include "datasets/manifest.h"

namespace alvinn::datasets {

namespace fs = std::filesystem;

namespace {

// Uniform in [0, 1), a pure function of key and seed (portable, unlike std::shuffle).
double split_draw(const std::string& key, uint64_t seed) {
  const uint64_t h = fnv1a64_text(key);
  return double(splitmix64(h ^ splitmix64(seed)) >> 11) * 0x1.0p-53;
}

void append_sample(SampleSet& s, const uint8_t* frame, double curvature, int32_t bin,
                   int32_t episode, uint8_t command) {
  s.frames.insert(s.frames.end(), frame, frame + s.frame_bytes());
  s.command.push_back(command);
  s.curvature_per_m.push_back(curvature);
  s.bin.push_back(bin);
  s.weight.push_back(1.0f);
  s.episode.push_back(episode);
}

// Left-right mirror image of a rows x cols x channels frame.
void append_mirrored(SampleSet& s, const uint8_t* frame, double curvature, int32_t bin,
                     int32_t episode, int bins_n, uint8_t command) {
  const size_t start = s.frames.size();
  s.frames.resize(start + s.frame_bytes());
  uint8_t* out = s.frames.data() + start;
  const int c = s.channels;
  for (int r = 0; r < s.rows; ++r)
    for (int x = 0; x < s.cols; ++x)
      for (int k = 0; k < c; ++k)
        out[(size_t(r) * s.cols + x) * c + k] =
            frame[(size_t(r) * s.cols + (s.cols - 1 - x)) * c + k];
  s.curvature_per_m.push_back(-curvature);
  s.command.push_back(mirrored_command(command));
  s.bin.push_back(bins_n - 1 - bin);
  s.weight.push_back(1.0f);
  s.episode.push_back(episode);
}

bool mirror_this(const TrainingOptions& o, uint8_t command) {
  return o.mirror && (o.mirror_turns || (command != kCommandLeft && command != kCommandRight));
}

void add_episode(SampleSet& s, const Episode& e, int32_t index, const TrainingOptions& o) {
  for (size_t i = 0; i < e.steps(); ++i) {
    const uint8_t c = e.command(i);
    append_sample(s, e.frame(i), e.expert_curvature_per_m[i], e.expert_bin[i], index, c);
    if (mirror_this(o, c))
      append_mirrored(s, e.frame(i), e.expert_curvature_per_m[i], e.expert_bin[i], index,
                      e.bins.count, c);
  }
  if (!o.include_recovery) return;
  const auto& rv = e.recovery;
  for (size_t i = 0; i < rv.count(); ++i) {
    const uint8_t* f = rv.frames.data() + i * e.frame_bytes();
    // A recovery view was rendered at its source step: the command of that step.
    const size_t at = static_cast<size_t>(rv.source_step[i]);
    const uint8_t c = at < e.steps() ? e.command(at) : kCommandFollowLane;
    append_sample(s, f, rv.expert_curvature_per_m[i], rv.expert_bin[i], index, c);
    if (mirror_this(o, c))
      append_mirrored(s, f, rv.expert_curvature_per_m[i], rv.expert_bin[i], index, e.bins.count,
                      c);
  }
}

// Multiplies every weight by the inverse frequency of its sample's key (clipped at
// max_weight), so that each key present carries the same total weight before the clip; mean 1
// afterwards. Keys are in [0, key_count).
template <class Key>
void equalise_weight_by(SampleSet& s, const std::vector<Key>& key, size_t key_count,
                        double max_weight) {
  if (s.size() == 0) return;
  std::vector<double> count(key_count, 0.0);
  for (Key k : key) count[size_t(k)] += 1;
  const double present =
      double(std::count_if(count.begin(), count.end(), [](double c) { return c > 0; }));
  double sum = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const double w = double(s.size()) / (present * count[size_t(key[i])]);
    s.weight[i] = float(double(s.weight[i]) * std::min(w, max_weight));
    sum += s.weight[i];
  }
  const double scale = double(s.size()) / sum;
  for (float& w : s.weight) w = float(w * scale);
}

// Each occupied steering bin gets the same total weight, clipped for very rare bins.
void balance(SampleSet& s, int bins_n, double max_weight) {
  equalise_weight_by(s, s.bin, size_t(bins_n), max_weight);
}

// Each route command present gets the same total weight (Codevilla et al.).
void balance_commands(SampleSet& s, double max_weight) {
  equalise_weight_by(s, s.command, 256, max_weight);
}

// Last component of a folder path ("runs/a/iter_0/" -> "iter_0").
std::string folder_name(const fs::path& dir) {
  fs::path p = dir.lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

}  // namespace

uint8_t mirrored_command(uint8_t command) {
  if (command == kCommandLeft) return kCommandRight;
  if (command == kCommandRight) return kCommandLeft;
  if (command == kCommandChangeLeft) return kCommandChangeRight;
  if (command == kCommandChangeRight) return kCommandChangeLeft;
  return command;
}

double SampleSet::mean_curvature_per_m() const {
  double num = 0, den = 0;
  for (size_t i = 0; i < size(); ++i) {
    num += double(weight[i]) * curvature_per_m[i];
    den += weight[i];
  }
  return den > 0 ? num / den : 0.0;
}

bool is_validation_episode(const std::string& key, uint64_t seed, double fraction) {
  return split_draw(key, seed) < fraction;
}

TrainingData load_training_data(const std::vector<fs::path>& dirs, const TrainingOptions& o) {
  if (!(o.validation_fraction >= 0 && o.validation_fraction < 1))
    throw Error("training options: validation fraction must lie in [0, 1)");
  struct Item {
    fs::path path;
    std::string key;
    ManifestEntry entry;
    double draw;
  };
  std::vector<Item> items;
  for (const auto& dir : dirs) {
    const Manifest m = read_manifest(dir);
    const std::string folder = folder_name(dir);
    for (const auto& e : m.episodes) {
      const std::string key = folder + "/" + e.file;
      items.push_back({dir / e.file, key, e, split_draw(key, o.split_seed)});
    }
  }
  TrainingData data;
  std::vector<bool> validation(items.size());
  for (size_t i = 0; i < items.size(); ++i) validation[i] = items[i].draw < o.validation_fraction;
  // With few episodes the draw can leave one side empty: then move the extreme episode.
  if (items.size() >= 2 && o.validation_fraction > 0) {
    auto cmp = [&](size_t a, size_t b) { return items[a].draw < items[b].draw; };
    std::vector<size_t> idx(items.size());
    for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    if (std::none_of(validation.begin(), validation.end(), [](bool v) { return v; }))
      validation[*std::min_element(idx.begin(), idx.end(), cmp)] = true;
    if (std::all_of(validation.begin(), validation.end(), [](bool v) { return v; }))
      validation[*std::max_element(idx.begin(), idx.end(), cmp)] = false;
  }
  bool first = true;
  for (size_t i = 0; i < items.size(); ++i) {
    // The manifest is what counts: train only on the very files it counted (cheap next to
    // reading them), and on what it says they hold.
    const ManifestEntry& entry = items[i].entry;
    const Episode e = read_counted_episode(items[i].path.parent_path(), entry);
    if (e.steps() != entry.steps || e.scenario != entry.scenario || e.seed != entry.seed) {
      throw Error(items[i].path.string(),
                  "holds " + std::to_string(e.steps()) + " steps of " + e.scenario + ", seed " +
                      std::to_string(e.seed) + ", but the manifest lists " +
                      std::to_string(entry.steps) + " steps of " + entry.scenario + ", seed " +
                      std::to_string(entry.seed));
    }
    if (first) {
      data.bins = e.bins;
      for (SampleSet* s : {&data.train, &data.validation}) {
        s->rows = e.rows;
        s->cols = e.cols;
        s->channels = e.channels;
      }
      first = false;
    } else if (e.rows != data.train.rows || e.cols != data.train.cols ||
               e.channels != data.train.channels) {
      throw Error(items[i].path.string(), "frame geometry differs from the first episode's");
    } else if (e.bins.count != data.bins.count ||
               e.bins.kappa_max_per_m != data.bins.kappa_max_per_m ||
               e.bins.warp_knee_per_m != data.bins.warp_knee_per_m) {
      throw Error(items[i].path.string(), "bin layout differs from the first episode's");
    }
    data.episodes.push_back(items[i].key);
    data.episode_is_validation.push_back(validation[i]);
    add_episode(validation[i] ? data.validation : data.train, e, int32_t(i), o);
  }
  if (o.balance == Balance::kInverseBinFrequency) {
    balance(data.train, data.bins.count, o.max_weight);
    balance(data.validation, data.bins.count, o.max_weight);
  }
  if (o.balance_commands) {
    balance_commands(data.train, o.max_weight);
    balance_commands(data.validation, o.max_weight);
  }
  return data;
}

std::vector<size_t> weighted_order(const SampleSet& set, uint64_t seed) {
  std::vector<size_t> order(set.size());
  if (set.size() == 0) return order;
  std::discrete_distribution<size_t> pick(set.weight.begin(), set.weight.end());
  std::mt19937_64 rng(seed);
  for (auto& i : order) i = pick(rng);
  return order;
}

}  // namespace alvinn::datasets
