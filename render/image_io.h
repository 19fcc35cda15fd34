#pragma once
// Writing frames as PNG files for people to look at (README pictures, debugging).

#include <cstdint>
#include <span>
#include <string>

namespace alvinn::render {

// Writes a rows × cols image with 1 (gray) or 3 (R, G, B) interleaved channels, rows
// top-down, enlarged `scale` times with nearest-neighbour so pixels stay crisp, atomically
// (common/text_file.h). Throws alvinn::Error naming `path` if the arguments do not match or
// the file cannot be written.
void write_png(const std::string& path, int rows, int cols, int channels,
               std::span<const std::uint8_t> pixels, int scale = 1);

}  // namespace alvinn::render
