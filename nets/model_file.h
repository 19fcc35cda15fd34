#pragma once
// Model files (".alv"): a versioned little-endian binary, checked on load.
//
//   offset  field
//   0       magic "ALVNMODL" (8 bytes)
//   8       u32 format version (kModelFormatVersion)
//   12      u32 head kind (0 bins, 1 regression, 2 gaussian)
//   16      i32 bin count, f32 κmax [1/m], f32 σ [bins]
//   28      f32 bin warp knee [1/m] (BinLayout::warp_knee_per_m, 0 = uniform; version ≥ 4
//           only: the offsets below are for version ≥ 4, 4 bytes less before it)
//   32      i32 channels, i32 height, i32 width, f32 mean, f32 scale (input spec)
//   52      u32 M = 0 or channels·height·width, then M f32 per-pixel means and M f32
//           per-pixel scales (InputSpec::pixel_mean/pixel_scale; version ≥ 2 only)
//   56+8M   u32 architecture length L, then L bytes of architecture text (nets/arch.h)
//   60+8M+L u64 parameter count P, then P f32 parameters (Network::params order)
//   end−8   u64 FNV-1a 64 checksum of every byte before it (common/hash.h)
//
// Older versions still load: version 1 files have no M field (the architecture length
// follows the scale), versions 1–3 no warp knee (uniform bins, decoded exactly as before).
// From version 3 the architecture text may hold conditioning stages ("cond K", "select K": a
// model that takes a conditioning input of K categories, nets/arch.h); versions 1 and 2 have
// none and load and run as they always did.
//
// Loading rejects — with alvinn::Error(path, problem), never a crash — a missing or
// unreadable file, a wrong magic, a newer or unknown version, a bad checksum (flipped or
// truncated), inconsistent fields, an architecture that does not parse, a parameter count
// that does not match the architecture, and non-finite weights.

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "common/hash.h"
#include "common/output_files.h"
#include "nets/model.h"

namespace alvinn::nets {

// The version that added each field (each reader gates its field on its own constant).
inline constexpr std::uint32_t kModelVersionPixelNormalisation = 2;  // per-pixel input spec
inline constexpr std::uint32_t kModelVersionConditioning = 3;        // cond/select stages
inline constexpr std::uint32_t kModelVersionBinWarp = 4;             // BinLayout::warp_knee_per_m

// Version written (the newest field's); every version up to it loads.
inline constexpr std::uint32_t kModelFormatVersion = kModelVersionBinWarp;

// Model files as an output kind (common/output_files.h): recognised by their magic, so that
// `train --out` replaces an older model but never, say, an episode of the dataset.
extern const FileKind kModelFileKind;

// The file image of a model (what save_model writes).
std::vector<std::uint8_t> serialize_model(const Model& model);

// Writes the model atomically (common/text_file.h: a temporary next to path, fsync,
// rename). Throws alvinn::Error(path, problem) when it cannot be written.
void save_model(const Model& model, const std::filesystem::path& path);

// Reads and checks a model file (see the header comment).
Model load_model(const std::filesystem::path& path);

// Parses a file image; `source` names it in errors.
Model parse_model(std::span<const std::uint8_t> bytes, const std::string& source);

}  // namespace alvinn::nets
