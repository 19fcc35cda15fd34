// `alvinn dataset export --format minari SOURCE... --out DIR`: a dataset folder, or a DAgger
// run's aggregate (iter_00/data, iter_01/data, ...), written in the Minari layout
// (datasets/minari_export.h) for Python's offline-learning tools.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/output_files.h"
#include "common/text_file.h"
#include "datasets/manifest.h"
#include "datasets/minari_export.h"
#include "drive/dagger/run_folder.h"
#include "tools/commands.h"

namespace alvinn::tools {

namespace {

namespace fs = std::filesystem;

constexpr const char* kExportMarker = "alvinn-export.json";

// An export folder: its marker says what it was made from; data/ is Minari's.
const FolderKind kMinariFolder = {
    "an alvinn Minari export", kExportMarker,
    [](const fs::path& p) {
      const auto j = nlohmann::json::parse(file_head(p, 64 * 1024), nullptr, false);
      return j.is_object() && j.value("alvinn_export", "") == "minari";
    },
    [](std::string_view name) { return name == kExportMarker || name == "data"; }};

struct ExportArgs {
  std::vector<std::string> sources;
  std::string out, format = "minari", id, actions = "driver";
  bool force = false;
};

// The dataset folders a source stands for: itself when it holds a manifest.json, a DAgger run
// folder's iterations in order (the aggregate its learner trained on) when it holds a
// config.toml; anything else is an error naming it.
std::vector<fs::path> dataset_folders(const fs::path& source) {
  std::error_code ec;
  if (!fs::is_directory(source, ec)) throw Error(source.string(), "no such folder");
  if (fs::exists(source / datasets::kManifestName, ec)) return {source};
  const drive::RunFolder run(source);
  if (fs::exists(run.config(), ec)) {
    std::vector<fs::path> dirs;
    for (int i = 0; fs::exists(run.data(i) / datasets::kManifestName, ec); ++i)
      dirs.push_back(run.data(i));
    if (dirs.empty())
      throw Error(source.string(), "a DAgger run folder without iteration data (no " +
                                       drive::RunFolder::iteration_name(0) + "/data/" +
                                       datasets::kManifestName + ")");
    return dirs;
  }
  throw Error(source.string(), std::string("neither a dataset folder (no ") +
                                   datasets::kManifestName +
                                   ") nor a DAgger run folder (no config.toml)");
}

void run_export(const ExportArgs& a) {
  std::vector<fs::path> dirs;
  std::string description = "alvinn episodes from";
  for (const std::string& s : a.sources) {
    for (const fs::path& d : dataset_folders(s)) dirs.push_back(d);
    description += " " + s;
  }
  // Every manifest is read before the output is claimed: a bad source costs nothing.
  for (const fs::path& d : dirs) datasets::read_manifest(d);
  StagedFolder staged(a.out, kMinariFolder, a.force, "--force");
  datasets::MinariOptions o;
  if (!a.id.empty()) o.dataset_id = a.id;
  o.actions =
      a.actions == "expert" ? datasets::MinariActions::kExpert : datasets::MinariActions::kDriver;
  o.description = description;
  const datasets::MinariSummary s =
      datasets::export_minari(dirs, staged.path(), o, [](std::size_t done, std::size_t total) {
        if (done == total || done % 20 == 0)
          std::fprintf(stderr, "\rexport: %zu/%zu episodes", done, total);
        if (done == total) std::fputc('\n', stderr);
      });
  nlohmann::json marker = {{"alvinn_export", "minari"},
                           {"program_version", ALVINN_VERSION},
                           {"dataset_id", o.dataset_id},
                           {"actions", datasets::minari_actions_name(o.actions)},
                           {"sources", a.sources}};
  write_file_atomically(staged.path() / kExportMarker, marker.dump(2) + "\n");
  const bool replaced = staged.replaces();
  staged.commit();
  std::printf("%s %s: Minari dataset '%s', %zu episodes, %zu transitions (actions: %s curvature)",
              replaced ? "replaced" : "wrote", a.out.c_str(), o.dataset_id.c_str(), s.episodes,
              s.transitions, datasets::minari_actions_name(o.actions));
  if (s.skipped > 0) std::printf(", %zu episodes of fewer than 2 steps skipped", s.skipped);
  std::printf("\n  read it with h5py: %s/data/main_data.hdf5; metadata: %s/data/metadata.json\n",
              a.out.c_str(), a.out.c_str());
}

}  // namespace

void register_dataset(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("dataset", "Work with datasets: export them to other formats");
  cmd->require_subcommand(1);
  auto args = std::make_shared<ExportArgs>();
  CLI::App* ex = cmd->add_subcommand(
      "export",
      "Write dataset folders (or a DAgger run's aggregate) in the Minari layout: "
      "DIR/data/main_data.hdf5 + metadata.json, one group per episode (docs/DATASETS.md)");
  ex->add_option("sources", args->sources,
                 "Dataset folders (with manifest.json) or DAgger run folders (their iter_NN/data)")
      ->required();
  ex->add_option("--format", args->format, "Output format")
      ->check(CLI::IsMember({"minari"}))
      ->capture_default_str();
  ex->add_option("-o,--out", args->out, "Output folder (a Minari dataset directory)")->required();
  ex->add_option("--id", args->id, "Minari dataset id (default alvinn/driving-v0)");
  ex->add_option("--actions", args->actions,
                 "driver: the curvature applied (true transitions); expert: the expert's label "
                 "of every visited state (the imitation target)")
      ->check(CLI::IsMember({"driver", "expert"}))
      ->capture_default_str();
  ex->add_flag("--force", args->force, "Replace an earlier export in --out");
  ex->callback([args]() { run_export(*args); });
}

}  // namespace alvinn::tools
