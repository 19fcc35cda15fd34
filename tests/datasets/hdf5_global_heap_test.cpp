// The global heap check that runs before libhdf5 reads variable-length strings: synthetic
// collections here; a real episode file with the fuzzer's corruption in episode_file_test.cpp.
#include "datasets/hdf5_global_heap.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

namespace alvinn::datasets {
namespace {

void put(std::string& b, std::size_t at, std::uint64_t v, std::size_t width) {
  for (std::size_t i = 0; i < width; ++i) b[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}

// A 4096-byte collection at byte `at` of `file`: objects 1 and 2 (sizes 14 and 7), then the
// free space (index 0) whose size is `free_size` (the rest of the collection when valid).
std::string file_with_collection(std::size_t at, std::uint64_t free_size) {
  std::string b(at + 4096 + 64, '\0');
  b.replace(at, 4, "GCOL");
  b[at + 4] = 1;
  put(b, at + 8, 4096, 8);
  std::size_t p = at + 16;
  for (std::uint64_t size : {14, 7}) {
    put(b, p, p == at + 16 ? 1 : 2, 2);
    put(b, p + 2, 1, 2);
    put(b, p + 8, size, 8);
    p += 16 + (size + 7) / 8 * 8;
  }
  put(b, p, 0, 2);
  put(b, p + 8, free_size, 8);
  return b;
}

constexpr std::uint64_t kRest = 4096 - 16 - 32 - 24;  // header, object 1, object 2

TEST(Hdf5GlobalHeap, AWellFormedCollectionPasses) {
  EXPECT_FALSE(global_heap_problem(file_with_collection(100, kRest)));
  EXPECT_FALSE(global_heap_problem(""));
  EXPECT_FALSE(global_heap_problem("GCOL"));  // too short to be a collection
}

TEST(Hdf5GlobalHeap, AFreeSpaceOfSizeZeroIsFound) {
  // libhdf5 1.10.8 loops forever on this one (the episode-file fuzzer's finding).
  const auto problem = global_heap_problem(file_with_collection(100, 0));
  ASSERT_TRUE(problem);
  EXPECT_NE(problem->find("collection at byte 100: object 0 at byte 172 states 0 bytes, which "
                          "never moves on"),
            std::string::npos)
      << *problem;
}

TEST(Hdf5GlobalHeap, AnObjectPastTheCollectionsEndIsFound) {
  const auto problem = global_heap_problem(file_with_collection(0, kRest + 8));
  ASSERT_TRUE(problem);
  EXPECT_NE(problem->find("runs past the collection's end"), std::string::npos) << *problem;
  std::string b = file_with_collection(0, kRest);
  put(b, 16 + 8, UINT64_MAX, 8);  // object 1's size wraps any sum
  EXPECT_TRUE(global_heap_problem(b));
}

TEST(Hdf5GlobalHeap, BytesThatOnlyLookLikeASignatureAreLeftAlone) {
  std::string b = file_with_collection(0, 0);
  b[4] = 2;  // another version: libhdf5 refuses it itself
  EXPECT_FALSE(global_heap_problem(b));
  b = file_with_collection(0, 0);
  put(b, 8, 1ull << 40, 8);  // a stated size larger than the file: not a collection
  EXPECT_FALSE(global_heap_problem(b));
}

TEST(Hdf5GlobalHeap, TheSuperblocksLengthWidthIsUsed) {
  // Superblock version 0 stating 4-byte lengths; the collection's fields are then 4 bytes.
  std::string b(1024 + 4096, '\0');
  b.replace(0, 8, "\x89HDF\r\n\x1a\n", 8);
  b[13] = 8;
  b[14] = 4;
  const std::size_t at = 1024;
  b.replace(at, 4, "GCOL");
  b[at + 4] = 1;
  put(b, at + 8, 4096, 4);
  put(b, at + 12, 1, 2);      // object 1
  put(b, at + 12 + 8, 0, 4);  // of size 0: 12 bytes of header, then the free space
  put(b, at + 24, 0, 2);
  put(b, at + 24 + 8, 4096 - 24, 4);
  EXPECT_FALSE(global_heap_problem(b));
  put(b, at + 24 + 8, 0, 4);
  EXPECT_TRUE(global_heap_problem(b));
}

}  // namespace
}  // namespace alvinn::datasets
