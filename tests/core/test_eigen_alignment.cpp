// Eigen's heap blocks are aligned as its vectorised loads assume. The sanitizer build defines
// EIGEN_MALLOC_ALREADY_ALIGNED=1 (decision 117): Eigen then takes malloc's pointer as it is, and
// its own check of that alignment is an eigen_assert, off under NDEBUG. This test is that check
// for ASan's allocator (and glibc's in Release), over many sizes with frees in between.
#include <gtest/gtest.h>
#include <sanitizer.hpp>

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace {

bool aligned(const void* p) {
  return reinterpret_cast<std::uintptr_t>(p) % static_cast<std::uintptr_t>(EIGEN_DEFAULT_ALIGN_BYTES) == 0;
}

}  // namespace

TEST(EigenAlignment, HeapBlocksAreAligned) {
  long misaligned = 0, blocks = 0;
  std::vector<Eigen::VectorXd> kept;
  for (int round = 0; round < 4; ++round) {
    for (Eigen::Index n = 1; n <= 1500; ++n) {
      Eigen::VectorXd v(n);
      Eigen::MatrixXd m(n % 37 + 1, n % 11 + 1);
      Eigen::VectorXf f(n + round);
      Eigen::VectorXi i(n % 5 + 2);
      for (const void* p : {static_cast<const void*>(v.data()), static_cast<const void*>(m.data()),
                            static_cast<const void*>(f.data()), static_cast<const void*>(i.data())}) {
        ++blocks;
        misaligned += !aligned(p);
      }
      if (n % 7 == round) kept.push_back(v);  // keep some blocks alive so later ones land elsewhere
    }
  }
  for (const auto& v : kept) misaligned += !aligned(v.data());
  EXPECT_EQ(misaligned, 0) << "of " << blocks << " blocks";
  EXPECT_GT(blocks, 20000);
}

// The sanitizer build really uses plain malloc: without the definition gcc's __SANITIZE_ADDRESS__
// switches Eigen to its offset allocator, which libompl's plain frees cannot release (clang does
// not define __SANITIZE_ADDRESS__, so Eigen takes plain malloc there by itself).
TEST(EigenAlignment, SanitizerBuildUsesPlainMalloc) {
#if TUBEWALK_TEST_ASAN
  EXPECT_EQ(EIGEN_MALLOC_ALREADY_ALIGNED, 1);
#else
  GTEST_SKIP() << "not an AddressSanitizer build";
#endif
}
