#pragma once
// Text (and byte) files read whole, and written so that a reader never sees half a file:
// write a temporary next to the target, fsync it, rename it over the target, fsync the
// folder. Every writer of the program uses this one temporary naming, so one clean-up
// (remove_stale_temporaries) finds what any killed writer left:
//   FOLDER/STEM.tmp-PID.EXT   e.g. model.tmp-4711.alv, manifest.tmp-4711.json
// (the extension is kept because encoders such as OpenCV's choose the format by it).
// A temporary is owned by the process that holds the flock of its lock file beside it,
// TEMPORARY.lock (common/file_lock.h), from before the temporary exists until after it is
// renamed or removed; the clean-up removes a temporary only when it can take that lock at
// once and the lock file says it is an alvinn temporary's. A PID in a name proves nothing
// (another host or container sharing the folder, a reused PID, a user's file that looks like
// a temporary), so nothing without such a lock file is ever removed.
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

#include "common/file_lock.h"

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
// STEM.tmp-DIGITS.EXT (and so for its lock file, STEM.tmp-DIGITS.EXT.lock).
bool is_temporary_name(std::string_view file_name);

// True when `file_name` is a name temporary_path makes for `target` (of any process): the
// same rule as temporary_path, so "out.v2" matches "out.tmp-12.v2".
bool is_temporary_of(const std::filesystem::path& target, std::string_view file_name);

// Makes this process the owner of the temporary `tmp` (before it is created) until the
// returned lock is destroyed, which must be after `tmp` is renamed or removed. Waits while
// another process owns a temporary of the same name (another host or container with the same
// PID). Throws alvinn::Error when the lock file cannot be made, naming `target` (the user's
// file that `tmp` becomes) when given, else the lock file.
FileLock own_temporary(const std::filesystem::path& tmp, const std::filesystem::path& target = {});

// Removes the temporary `tmp` (a file, or a folder being staged, with all it holds) and its
// lock file when its owner is gone: the lock file is there, says it is an alvinn temporary's,
// and its lock can be taken without waiting. Returns true when `tmp` was removed.
bool remove_if_abandoned(const std::filesystem::path& tmp);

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
// whose owner is gone (remove_if_abandoned), and lock files left without their temporary;
// returns how many temporaries were removed. Never throws for a missing folder. With
// `recursive`, every folder below too.
int remove_stale_temporaries(const std::filesystem::path& folder, bool recursive = false);

// True while process `pid` runs on this host (or exists as another user's); for scratch
// folders in this host's TMPDIR (tools/scratch_dir.h), not for shared folders. A zombie counts as
// gone: a killed run's workers are orphans whose reaping is up to the init process, which in a
// container may take seconds or never happen, and their temporaries must not outlive them.
bool process_is_running(long pid);

}  // namespace alvinn
