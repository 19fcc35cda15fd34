#pragma once
// Text (and byte) files read whole, and written so that a reader never sees half a file:
// write a temporary next to the target, fsync it, rename it over the target, fsync the
// folder. Every writer of the program uses this one temporary naming, so one clean-up
// (remove_stale_temporaries) finds what any killed writer left:
//   FOLDER/STEM.tmp-PID.EXT   e.g. model.tmp-4711.alv, manifest.tmp-4711.json
// (the extension is kept because encoders such as OpenCV's choose the format by it).
//
// Test hook: when the environment variable ALVINN_TEST_STOP_BEFORE_RENAME is set and a
// target's path ends with its value, the writing process stops itself (SIGSTOP) once the
// temporary is complete, before the rename, so that a test can kill it at that moment
// deterministically (tests/common/text_file_test.cpp, tests/tools/dagger_command_test.cpp).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <string_view>

namespace alvinn {

// Largest file read_text_file reads unless told otherwise [bytes].
inline constexpr std::uintmax_t kMaxTextFileBytes = std::uintmax_t{256} << 20;
// Largest config file (a scenario, an experiment, a suite: text a person writes) [bytes].
inline constexpr std::uintmax_t kMaxConfigFileBytes = std::uintmax_t{16} << 20;

// The whole file as bytes. Throws alvinn::Error(path, problem) when it cannot be opened or
// read, or is larger than `max_bytes` (checked before anything is allocated for it).
std::string read_text_file(const std::filesystem::path& path,
                           std::uintmax_t max_bytes = kMaxTextFileBytes);

// "FOLDER/STEM.tmp-PID.EXT": the temporary this process writes while replacing `target`.
std::filesystem::path temporary_path(const std::filesystem::path& target);

// True for a name temporary_path makes (of any process): STEM.tmp-DIGITS or
// STEM.tmp-DIGITS.EXT.
bool is_temporary_name(std::string_view file_name);

// Fsyncs the complete temporary `tmp`, renames it to `target` (replacing it) and fsyncs
// the folder. Throws alvinn::Error(target, problem) on failure and removes `tmp` then.
void commit_temporary(const std::filesystem::path& tmp, const std::filesystem::path& target);

// Runs `write(tmp)` to make the temporary of `target`, then commits it. Whatever `write`
// throws is passed on after the temporary is removed.
void write_via_temporary(const std::filesystem::path& target,
                         const std::function<void(const std::filesystem::path& tmp)>& write);

// Writes `bytes` to `target` atomically. Throws alvinn::Error(target, problem) when the
// folder is missing or not writable, or the disk is full.
void write_file_atomically(const std::filesystem::path& target, std::string_view bytes);
void write_file_atomically(const std::filesystem::path& target,
                           std::span<const std::uint8_t> bytes);

// Copies `source` to `target` atomically. Throws alvinn::Error naming the file that fails.
void copy_file_atomically(const std::filesystem::path& source, const std::filesystem::path& target);

// Deletes the temporaries (is_temporary_name: files, and folders being staged) in `folder`
// whose writer process (the PID in the name) no longer runs; returns how many were removed.
// Never throws for a missing folder. With `recursive`, every folder below too.
int remove_stale_temporaries(const std::filesystem::path& folder, bool recursive = false);

// True while process `pid` runs (or exists as another user's). A zombie counts as gone: a
// killed run's workers are orphans whose reaping is up to the init process, which in a
// container may take seconds or never happen, and their temporaries must not outlive them.
bool process_is_running(long pid);

}  // namespace alvinn
