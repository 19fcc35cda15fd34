#pragma once
// The tiny DAgger run the command tests share (dagger_command_test.cpp, mpi_command_test.cpp):
// two iterations of short episodes on the oval, few epochs, no baselines: seconds, not minutes.

namespace alvinn::testing {

inline constexpr const char* kTinyDaggerConfig = R"(
[run]
seed = 5
workers = 2
[scenarios]
train = ["oval"]
heldout = []
[episodes]
per_iteration = 2
length_m = 80
eval_episodes = 1
eval_length_m = 60
traffic = 5
[dagger]
iterations = 2
[training]
epochs = 2
mlp = ""
[baselines]
bc = false
bc_recovery = false
)";

}  // namespace alvinn::testing
