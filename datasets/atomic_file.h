#pragma once
// Crash-safe file replacement: write to a temporary next to the target, fsync it, rename
// it over the target, fsync the directory. A reader sees the old file or the new one,
// never a partial one; a killed writer leaves only a "*.tmp-PID" file that scans ignore.

#include <filesystem>
#include <string_view>

namespace alvinn::datasets {

// "PATH.tmp-PID": the temporary name this process uses while writing `target`.
std::filesystem::path temporary_path(const std::filesystem::path& target);

// Fsyncs `tmp`, renames it to `target` (replacing it) and fsyncs the directory.
// Throws alvinn::Error(target, problem) on failure and removes `tmp` then.
void commit_temporary(const std::filesystem::path& tmp, const std::filesystem::path& target);

// Writes `bytes` to `target` atomically (temporary_path + commit_temporary). Throws
// alvinn::Error(target, problem) when the directory is missing or not writable.
void write_file_atomically(const std::filesystem::path& target, std::string_view bytes);

// Deletes "*.tmp-*" leftovers of killed writers in `dir` whose writer process (the PID in
// the name) no longer runs; returns how many were removed. Never throws for a missing dir.
int remove_stale_temporaries(const std::filesystem::path& dir);

}  // namespace alvinn::datasets
