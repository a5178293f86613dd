// LargeBuffer (src/search/internal/large_buffer.hpp), the scratch array of the voxel grid: small buffers
// from malloc, large ones mapped (huge pages on Linux); both hold what is written, move and reset cleanly.
#include <gtest/gtest.h>

#include <cstdint>
#include <utility>

#include "search/internal/large_buffer.hpp"

namespace rpk {
namespace {

void fill_and_check(internal::LargeBuffer<std::uint64_t>& b) {
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = i * 2654435761u;
  std::uint64_t bad = 0;
  for (std::size_t i = 0; i < b.size(); ++i) bad += b[i] != i * 2654435761u ? 1 : 0;
  EXPECT_EQ(bad, 0u);
}

TEST(LargeBuffer, SmallAndMappedBuffersHoldTheirContents) {
  for (const std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(1000), std::size_t(3) << 20}) {  // 3M x 8 B = 24 MB: mapped
    internal::LargeBuffer<std::uint64_t> b(n);
    ASSERT_EQ(b.size(), n);
    if (n > 0) {
      ASSERT_NE(b.data(), nullptr);
    }
    fill_and_check(b);
    EXPECT_EQ(b.end() - b.begin(), std::ptrdiff_t(n));
  }
}

TEST(LargeBuffer, MovesAndResets) {
  internal::LargeBuffer<std::uint64_t> a(std::size_t(1) << 20);
  fill_and_check(a);
  const std::uint64_t* data = a.data();
  internal::LargeBuffer<std::uint64_t> b(std::move(a));
  EXPECT_EQ(b.data(), data);
  EXPECT_EQ(b[12345], std::uint64_t(12345) * 2654435761u);
  internal::LargeBuffer<std::uint64_t> c(10);
  c = std::move(b);
  EXPECT_EQ(c.size(), std::size_t(1) << 20);
  EXPECT_EQ(c[7], std::uint64_t(7) * 2654435761u);
  c.reset();
  EXPECT_EQ(c.size(), 0u);
  EXPECT_EQ(c.data(), nullptr);
}

}  // namespace
}  // namespace rpk
