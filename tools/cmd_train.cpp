// `alvinn train`: trains an ALVINN network (MLP or CNN) on labelled frames — the
// episodes of dataset folders (`--data`, recorded by `alvinn collect` or `alvinn
// dagger`) or a generated road (`--synthetic`) — and writes a model file; `--demo`
// trains both built-ins on the synthetic road and shows what they learned.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/output_files.h"
#include "common/problems.h"
#include "common/steering_bins.h"
#include "drive/dagger/dagger_config.h"
#include "drive/dagger/training_input.h"
#include "nets/arch.h"
#include "nets/model_file.h"
#include "nets/synthetic_road.h"
#include "nets/trainer.h"
#include "tools/cli_options.h"
#include "tools/commands.h"

namespace alvinn::tools {
namespace {

// Everything `alvinn train` was asked for.
struct TrainOptions {
  std::string model = "mlp"; // built-in, description, or FILE.alv (warm start)
  std::string head = "bins";
  std::string out;
  int epochs = 30;
  int batch = 64;
  float lr = 3e-3f;
  std::uint64_t seed = 1;
  int threads = 1;
  std::string optimizer = "adam";
  std::string schedule = "cosine";
  float weight_decay = 0.0f;
  int patience = 0;
  double val_fraction = 0.2;
  int synthetic = 0; // samples of the synthetic road (0 = not used)
  std::vector<std::string> data; // dataset folders (`--data`, drive/dagger/training_input.h)
  bool recovery = false;         // also train on the datasets' recovery views
  int bins = kDefaultBinCount;
  float kappa_max = static_cast<float>(kDefaultKappaMaxPerM); // [1/m]
  float sigma = static_cast<float>(kDefaultBinSigma);         // [bins]
  float bin_warp = 0.0f;  // [1/m] knee of the asinh bin warp (0 = uniform bins)
  bool demo = false;
  bool quiet = false;
};

// Training (and optional separate validation) samples.
struct DataSource {
  std::unique_ptr<nets::TrainingSet> train;
  std::unique_ptr<nets::TrainingSet> validation; // null: split off val_fraction
  std::string description;
};

// The one place that decides where samples come from: dataset folders (`--data`,
// split by episode) or the synthetic road (`--synthetic`).
DataSource make_data_source(const TrainOptions &o) {
  DataSource d;
  if (!o.data.empty()) {
    datasets::TrainingOptions to;
    to.validation_fraction = o.val_fraction;
    to.split_seed = o.seed;
    to.include_recovery = o.recovery;
    drive::DatasetTrainingInput in = drive::load_dataset_training_input(
        std::vector<std::filesystem::path>(o.data.begin(), o.data.end()), to);
    d.train = std::move(in.train);
    if (in.validation->size() > 0)
      d.validation = std::move(in.validation);
    d.description = in.description;
    return d;
  }
  if (o.synthetic > 0) {
    nets::SyntheticRoadConfig road;
    road.kappa_max_per_m = o.kappa_max;
    d.train = std::make_unique<nets::InMemoryTrainingSet>(
        nets::make_synthetic_road(road, o.synthetic, o.seed * 7919 + 1));
    d.description = std::to_string(o.synthetic) + " synthetic road frames";
    return d;
  }
  throw Error("alvinn train",
              "no training data: give --data DIR... or --synthetic N (or --demo)");
}

bool is_model_file(const std::string &s) {
  return s.size() > 4 && s.compare(s.size() - 4, 4, ".alv") == 0;
}

std::vector<std::string> option_problems(const TrainOptions &o) {
  std::vector<std::string> p;
  if (o.head != "bins" && o.head != "regression" && o.head != "gaussian")
    p.push_back("--head must be bins, regression or gaussian");
  if (o.optimizer != "sgd" && o.optimizer != "adam")
    p.push_back("--optimizer must be sgd or adam");
  if (o.schedule != "constant" && o.schedule != "step" &&
      o.schedule != "cosine")
    p.push_back("--schedule must be constant, step or cosine");
  if (!o.demo && o.out.empty())
    p.push_back("--out MODEL.alv is required");
  return p;
}

nets::TrainConfig train_config(const TrainOptions &o, int epochs) {
  nets::TrainConfig c;
  c.epochs = epochs;
  c.batch = o.batch;
  c.seed = o.seed;
  c.threads = o.threads;
  c.patience = o.patience;
  c.validation_fraction = o.val_fraction;
  c.optimizer.kind = o.optimizer == "sgd" ? nets::OptimizerKind::kSgd
                                          : nets::OptimizerKind::kAdam;
  c.optimizer.learning_rate = o.lr;
  c.optimizer.weight_decay = o.weight_decay;
  c.optimizer.schedule = o.schedule == "step"     ? nets::LrSchedule::kStep
                         : o.schedule == "cosine" ? nets::LrSchedule::kCosine
                                                  : nets::LrSchedule::kConstant;
  c.optimizer.total_epochs = epochs;
  c.optimizer.step_epochs = std::max(1, epochs / 3);
  return c;
}

nets::Model make_or_load_model(const TrainOptions &o) {
  if (is_model_file(o.model))
    return nets::load_model(o.model);
  const nets::HeadKind head = o.head == "regression"
                                  ? nets::HeadKind::kRegression
                              : o.head == "gaussian" ? nets::HeadKind::kGaussian
                                                     : nets::HeadKind::kBins;
  nets::BinLayout bins;
  bins.count = o.bins;
  bins.kappa_max_per_m = o.kappa_max;
  bins.sigma_bins = o.sigma;
  bins.warp_knee_per_m = o.bin_warp;
  std::string arch = o.model;
  // Built-ins get the head's output count unless the user set N.
  if (nets::is_builtin_architecture(arch) &&
      arch.find("N=") == std::string::npos) {
    arch += (arch.find(':') == std::string::npos ? ":N=" : ",N=") +
            std::to_string(nets::head_outputs(head, bins));
  }
  return nets::make_model(arch, head, bins, nets::InputSpec{}, o.seed,
                          "--model " + o.model);
}

void print_epoch(const char *name, const nets::EpochReport &e) {
  std::printf("%-4s epoch %3d  lr %.2e  train loss %.4f  val loss %.4f  within "
              "1 bin %5.1f%%  "
              "mean |err| %.5f 1/m  %8.0f samples/s%s\n",
              name, e.epoch, e.learning_rate, e.train_loss, e.validation.loss,
              100.0 * e.validation.within_one_bin,
              e.validation.mean_abs_error_per_m, e.samples_per_s,
              e.best ? "  *" : "");
  std::fflush(stdout);
}

// A 30×32 frame as text, two characters per pixel so it keeps its aspect.
void print_frame(const std::uint8_t *frame, int h, int w) {
  static const char kRamp[] = " .:-=+*#%@";
  for (int r = 0; r < h; ++r) {
    std::string line = "    ";
    for (int c = 0; c < w; ++c) {
      const char ch = kRamp[frame[r * w + c] * 9 / 255];
      line += ch;
      line += ch;
    }
    std::printf("%s\n", line.c_str());
  }
}

// The bins drawn left turn → right turn (as a driver sees them): T true, P
// predicted.
void print_bins(const nets::BinLayout &l, float truth, float pred) {
  const int t = l.nearest_bin(truth), p = l.nearest_bin(pred);
  std::string line;
  for (int i = l.count - 1; i >= 0; --i)
    line += i == t && i == p ? '*' : i == t ? 'T' : i == p ? 'P' : '.';
  std::printf("    left |%s| right   true %+.4f 1/m (bin %d)  predicted %+.4f "
              "1/m (bin %d)\n",
              line.c_str(), truth, t, pred, p);
}

void run_train(const TrainOptions &o) {
  Problems problems;
  problems.add_all(option_problems(o));
  problems.throw_if_any("alvinn train");
  // Before any work: the output must be writable and, when it exists, a model file.
  const bool replacing = claim_output_file(o.out, nets::kModelFileKind);
  DataSource data = make_data_source(o);
  nets::Model model = make_or_load_model(o);
  const nets::TrainConfig cfg = train_config(o, o.epochs);
  if (!o.quiet) {
    std::printf("training %s (%s head, %zu params) on %s\n%s", o.model.c_str(),
                nets::head_name(model.head), model.net.param_count(),
                data.description.c_str(), model.net.summary().c_str());
  }
  const auto result = nets::train(model, *data.train, data.validation.get(),
                                  cfg, [&](const nets::EpochReport &e) {
                                    if (!o.quiet)
                                      print_epoch("", e);
                                  });
  nets::save_model(model, o.out);
  std::printf("best epoch %d: val within 1 bin %.1f%%, mean |err| %.5f 1/m -> %s%s\n",
              result.best_epoch, 100.0 * result.best.within_one_bin,
              result.best.mean_abs_error_per_m, o.out.c_str(),
              replacing ? " (replaced the model file that was there)" : "");
}

// Trains both built-ins on the same synthetic road and prints what they
// learned.
void run_demo(const TrainOptions &o) {
  const int samples = o.synthetic > 0 ? o.synthetic : 4000;
  nets::SyntheticRoadConfig road;
  road.kappa_max_per_m = o.kappa_max;
  const auto train_set =
      nets::make_synthetic_road(road, samples, o.seed * 7919 + 1);
  const auto val_set = nets::make_synthetic_road(road, 1000, o.seed * 7919 + 2);
  std::printf("alvinn demo: %d synthetic 30x32 road frames for training, 1000 "
              "for validation;\n"
              "the road's slant sets the curvature, %d steering bins over "
              "+-%.3f 1/m.\n\n",
              samples, o.bins, o.kappa_max);
  struct Row {
    std::string name;
    nets::Metrics val;
    double samples_per_s;
    std::size_t params;
    int epochs;
  };
  std::vector<Row> rows;
  const std::size_t shown = 17; // the validation frame drawn at the end
  if (!o.out.empty()) {
    for (const char* name : {"mlp", "cnn"})
      claim_output_file(o.out + "/" + name + ".alv", nets::kModelFileKind);
  }
  for (const char *name : {"mlp", "cnn"}) {
    TrainOptions mo = o;
    mo.model = name;
    nets::Model model = make_or_load_model(mo);
    // The MLP needs more passes than the CNN (few, saturating hidden units).
    const int epochs =
        o.epochs != 30 ? o.epochs : (std::string(name) == "mlp" ? 30 : 8);
    mo.lr = std::string(name) == "mlp" ? o.lr : std::min(o.lr, 1e-3f);
    nets::TrainConfig cfg = train_config(mo, epochs);
    cfg.batch = 32;
    std::printf("%s: %s", name, model.net.summary().c_str());
    const auto r =
        nets::train(model, train_set, &val_set, cfg,
                    [&](const nets::EpochReport &e) { print_epoch(name, e); });
    double sps = 0;
    for (const auto &e : r.epochs)
      sps += e.samples_per_s / r.epochs.size();
    rows.push_back({name, r.best, sps, model.net.param_count(), epochs});
    if (!o.out.empty()) {
      const std::string path = o.out + "/" + name + ".alv";
      nets::save_model(model, path);
      std::printf("%s: saved %s\n", name, path.c_str());
    }
    // One validation frame with the true and the predicted steering.
    nets::Workspace ws;
    ws.prepare(model.net, 1);
    nets::normalise_frames(model.input, val_set.frame(shown), 1, ws.input());
    model.net.forward(ws);
    const float pred = nets::decode_curvature(
        model.head, model.bins,
        std::span<const float>(ws.output().data(), ws.output().sample_size()));
    if (std::string(name) == "mlp") {
      std::printf("\nvalidation frame %zu:\n", shown);
      print_frame(val_set.frame(shown), 30, 32);
    }
    std::printf("%s:\n", name);
    print_bins(model.bins, val_set.curvature_per_m(shown), pred);
    std::printf("\n");
  }
  std::printf("%-5s %8s %7s %16s %18s %14s\n", "model", "params", "epochs",
              "val within 1 bin", "mean |err| [1/m]", "train samples/s");
  for (const auto &r : rows) {
    std::printf("%-5s %8zu %7d %15.1f%% %18.5f %14.0f\n", r.name.c_str(),
                r.params, r.epochs, 100.0 * r.val.within_one_bin,
                r.val.mean_abs_error_per_m, r.samples_per_s);
  }
}

} // namespace

void register_train(CLI::App &app) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App *cmd =
      app.add_subcommand("train", "Train an ALVINN steering network (mlp, cnn "
                                  "or a description) into a model file");
  cmd->add_option("--model", o->model,
                  "mlp | mlp:H=8 | cnn | 'in 1x30x32 | fc 5 sigmoid | fc 30' | "
                  "FILE.alv (warm start)");
  cmd->add_option("--head", o->head,
                  "Output head: bins | regression | gaussian");
  add_out_option(cmd, o->out, "Model file to write (MODEL.alv); with --demo a folder", false);
  // The ranges of the options an experiment config has too are its keys' (dagger_config.h).
  const auto key = [](const char* k) { return in_range(drive::dagger_config_key_range(k)); };
  cmd->add_option("--epochs", o->epochs, "Passes over the training set")
      ->check(key("training.epochs"));
  cmd->add_option("--batch", o->batch, "Samples per step")->check(key("training.batch"));
  cmd->add_option("--lr", o->lr, "Learning rate")->check(key("training.learning_rate"));
  add_seed_option(cmd, o->seed, "Seed of initialisation, shuffling and split");
  cmd->add_option("--threads", o->threads,
                  "Training threads, each a fixed shard of every batch (one count, one model)")
      ->check(in_range(Range::integers(1, 64)));
  cmd->add_option("--optimizer", o->optimizer, "sgd | adam");
  cmd->add_option("--schedule", o->schedule,
                  "Learning-rate schedule: constant | step | cosine");
  cmd->add_option("--weight-decay", o->weight_decay, "Weight decay")
      ->check(in_range(Range::half_open(0, 1)));
  cmd->add_option("--patience", o->patience, "Early stopping after N epochs without gain (0 = off)")
      ->check(in_range(Range::integers(0, 1000)));
  cmd->add_option("--val-fraction", o->val_fraction, "Share held out for validation")
      ->check(key("training.validation_fraction"));
  cmd->add_option("--synthetic", o->synthetic, "Train on N generated road frames")
      ->check(in_range(Range::integers(0, 10000000)));
  cmd->add_option("--data", o->data,
                  "Train on the episodes of dataset folders (alvinn collect/dagger)");
  add_recovery_flag(cmd, o->recovery, "With --data: also train on the recovery views");
  cmd->add_option("--bins", o->bins, "Number of steering bins")
      ->check(in_range(Range::integers(2, kMaxBins)));
  cmd->add_option("--kappa-max", o->kappa_max, "Curvature of the outer bins [1/m]")
      ->check(in_range(Range{0, 1, true, false, false}));
  cmd->add_option("--sigma", o->sigma, "Width of the target hump [bins]")
      ->check(in_range(Range{0, kMaxBins, true, false, false}));
  cmd->add_option("--bin-warp", o->bin_warp,
                  "Knee of the asinh bin spacing [1/m], 0 = uniform (common/steering_bins.h; "
                  "the junction layout: --bins 40 --kappa-max 0.125 --bin-warp 0.0125; turns: "
                  "--bins 46 --kappa-max 0.2 --bin-warp 0.0125)")
      ->check(in_range(Range::closed(0, 1)));
  cmd->add_flag("--demo", o->demo,
                "Train mlp and cnn on the synthetic road and show the result");
  add_quiet_flag(cmd, o->quiet, "Only the final line");
  cmd->callback([o] {
    if (o->demo) {
      run_demo(*o);
    } else {
      run_train(*o);
    }
  });
}

} // namespace alvinn::tools
