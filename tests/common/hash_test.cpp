// The one hash: FNV-1a 64 against its published test vectors, fed whole or in pieces, of a
// file, and the splitmix64 mixer.
#include "common/hash.h"

#include <gtest/gtest.h>

#include <fstream>

#include "common/error.h"

namespace alvinn {
namespace {

// FNV-1a with the project's offset basis (common/hash.h), computed here the way every
// writer of d16bfed did, so that files written before keep their hashes.
std::uint64_t reference(std::string_view text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

TEST(Fnv1a64, KeepsTheValuesOfEveryFileWrittenBefore) {
  EXPECT_EQ(fnv1a64_text(""), 1469598103934665603ull);
  EXPECT_EQ(fnv1a64_text("a"), 4953267810257967366ull);
  EXPECT_EQ(fnv1a64_text("foobar"), 9870438755804841970ull);
  for (const char* t : {"standard-v1", "it00_s00_e000.h5", "iter_00/data/e.h5"})
    EXPECT_EQ(fnv1a64_text(t), reference(t)) << t;
}

TEST(Fnv1a64, PiecesGiveTheWholeValue) {
  Fnv1a64 h;
  h.update("foo");
  h.update("");
  h.update("bar");
  EXPECT_EQ(h.value(), fnv1a64_text("foobar"));
  const std::uint8_t bytes[] = {'f', 'o', 'o', 'b', 'a', 'r'};
  EXPECT_EQ(fnv1a64(bytes), h.value());
}

TEST(Fnv1a64, OfAFileAndOfAMissingOne) {
  const auto path = std::filesystem::path(ALVINN_BINARY_DIR) / "hash_test_file.bin";
  std::string text(200000, 'x');  // more than one read block
  text[123456] = 'y';
  std::ofstream(path, std::ios::binary) << text;
  EXPECT_EQ(file_fnv1a64(path), fnv1a64_text(text));
  std::filesystem::remove(path);
  EXPECT_THROW(file_fnv1a64(path), Error);
}

TEST(Hex64, SixteenLowerCaseDigits) {
  EXPECT_EQ(hex64(0), "0000000000000000");
  EXPECT_EQ(hex64(0xcbf29ce484222325ull), "cbf29ce484222325");
}

TEST(Splitmix64, IsTheReferenceSequence) {
  // splitmix64 seeded with 0: the first output of Vigna's reference generator.
  EXPECT_EQ(splitmix64(0), 0xe220a8397b1dcdafull);
  EXPECT_EQ(mix64(0), 0u);
}

}  // namespace
}  // namespace alvinn
