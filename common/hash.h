#pragma once
// The one hash of the project: FNV-1a 64 (file checksums of models, dataset manifests, suite
// and results hashes, the episode split and episode seeds) and the splitmix64 mixer that
// spreads its bits. Values are part of file formats: never change them.
//
// Note: the offset basis is 1469598103934665603, not FNV's published 14695981039346656037
// (0xcbf29ce484222325): a digit was lost when the hash was first written. Every model file,
// manifest, suite and results hash ever written uses this basis, so it stays; the prime is
// FNV's. The mixing is as good; only the published test vectors do not apply.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace alvinn {

// FNV-1a 64, fed piece by piece: the same value as one call over the concatenated bytes.
class Fnv1a64 {
 public:
  // Adds `n` bytes at `data`.
  void update(const void* data, std::size_t n);
  void update(std::string_view text) { update(text.data(), text.size()); }
  // The hash of everything added so far.
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 1469598103934665603ull;  // the FNV offset basis
};

// FNV-1a 64 of some bytes / of a text's bytes.
std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes);
std::uint64_t fnv1a64_text(std::string_view text);

// FNV-1a 64 of a file's bytes, read in blocks. Throws alvinn::Error naming the file when it
// cannot be read.
std::uint64_t file_fnv1a64(const std::filesystem::path& file);

// 16 lower-case hex digits of a 64-bit value (how hashes appear in files).
std::string hex64(std::uint64_t value);

// splitmix64's finaliser: every input bit reaches every output bit.
std::uint64_t mix64(std::uint64_t z);
// splitmix64: the finaliser over x plus the golden-ratio increment.
inline std::uint64_t splitmix64(std::uint64_t x) { return mix64(x + 0x9e3779b97f4a7c15ull); }

}  // namespace alvinn
