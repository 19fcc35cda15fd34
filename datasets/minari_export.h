#pragma once
// Datasets in the Minari layout (Farama Foundation's offline-RL/imitation format, storage
// "hdf5" of Minari 0.5), so that Python tools that read Minari or D4RL-style HDF5 take our
// episodes. Written into a dataset folder OUT:
//
//   OUT/data/main_data.hdf5   one group per episode, episode_0, episode_1, ... (in source
//                             order), each with
//     observations  uint8   [T+1, rows, cols] (or [T+1, rows, cols, C] when C > 1): frames
//     actions       float64 [T, 1]  curvature [1/m] (the driver's, or the expert's label)
//     rewards       float64 [T]     metres driven in the step (speed x step time)
//     terminations  bool    [T]     all false: a safety driver resets, nothing ends early
//     truncations   bool    [T]     true at the last step only (the episode's length limit)
//     infos/        float64/int32/uint8 [T+1] per recorded step: expert_curvature_per_m,
//                   expert_bin, driver_curvature_per_m, driver_is_expert, intervention,
//                   lateral_offset_m, heading_error_rad, pose_x_m, pose_y_m,
//                   pose_heading_rad, pose_speed_mps, time_s
//     attributes    id, total_steps (= T), seed (int64), and ours: scenario,
//                   dagger_iteration, beta, control_rate_hz, source (file name)
//   OUT/data/metadata.json    dataset_id, total_episodes, total_steps, data_format "hdf5",
//                   observation_space / action_space (Minari's serialised Box as JSON
//                   text), minari_version, author, algorithm_name, description, and ours:
//                   actions ("driver" or "expert"), bins (the steering-bin layout).
//
// An episode of N recorded steps becomes T = N - 1 transitions: Minari wants the observation
// after every action, and our files hold no frame after the last step, so the last step's
// action is not exported (its frame is the final observation). Episodes of fewer than 2 steps
// are skipped. Recovery views are not transitions and are not exported.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace alvinn::datasets {

// Which curvature the exported actions are.
enum class MinariActions {
  kDriver,  // what was applied (whoever drove): the environment's actual transitions
  kExpert,  // the expert's label of every visited state: the imitation target (DAgger's)
};

struct MinariOptions {
  std::string dataset_id = "alvinn/driving-v0";  // Minari's (namespace/)(env/)name(-vN)
  MinariActions actions = MinariActions::kDriver;
  std::string description;  // free text into metadata.json (e.g. the source folders)
};

struct MinariSummary {
  std::size_t episodes = 0;     // exported
  std::size_t transitions = 0;  // total_steps
  std::size_t skipped = 0;      // episodes with fewer than 2 steps
};

// Exports the counted episodes of `dataset_dirs` (folders with a manifest.json, in order;
// every file checked against its manifest entry first, datasets/manifest.h) into `out`, which
// must exist and be empty (the command writes into a staging folder). `progress(done, total)`
// is called after each episode. Throws alvinn::Error naming the file or folder at fault.
MinariSummary export_minari(const std::vector<std::filesystem::path>& dataset_dirs,
                            const std::filesystem::path& out, const MinariOptions& options,
                            const std::function<void(std::size_t, std::size_t)>& progress = {});

// "driver" / "expert".
const char* minari_actions_name(MinariActions actions);

}  // namespace alvinn::datasets
