// LZF compressor and decompressor written from the format description (see lzf.hpp): greedy matching
// over a hash table of 3-byte prefixes, offsets up to 8192, match lengths 3..264, literal runs up to 32.
#include "io/internal/lzf.hpp"

#include <algorithm>
#include <cstring>

namespace rpk::io::internal {

namespace {
constexpr std::size_t kMaxOffset = 1u << 13;       // 13 offset bits, stored minus one
constexpr std::size_t kMaxMatch = 7 + 255 + 2;     // 3 length bits + one extra byte, stored minus two
constexpr std::size_t kMaxLiteral = 32;            // 5 length bits, stored minus one
constexpr int kHashBits = 14;

inline std::uint32_t hash3(const std::uint8_t* p) {
  const std::uint32_t v = std::uint32_t(p[0]) << 16 | std::uint32_t(p[1]) << 8 | p[2];
  return (v * 2654435761u) >> (32 - kHashBits);
}

void flush_literals(std::vector<std::uint8_t>& out, const std::uint8_t* begin, const std::uint8_t* end) {
  while (begin < end) {
    const std::size_t n = std::min<std::size_t>(kMaxLiteral, std::size_t(end - begin));
    out.push_back(std::uint8_t(n - 1));
    out.insert(out.end(), begin, begin + n);
    begin += n;
  }
}
}  // namespace

std::vector<std::uint8_t> lzf_compress(const std::uint8_t* in, std::size_t n) {
  std::vector<std::uint8_t> out;
  out.reserve(n + n / 32 + 16);
  std::vector<std::int64_t> table(std::size_t(1) << kHashBits, -1);
  std::size_t i = 0, literal_start = 0;
  while (i + 2 < n) {
    const std::uint32_t h = hash3(in + i);
    const std::int64_t ref = table[h];
    table[h] = std::int64_t(i);
    if (ref >= 0 && i - std::size_t(ref) <= kMaxOffset && std::memcmp(in + ref, in + i, 3) == 0) {
      const std::size_t max_len = std::min(kMaxMatch, n - i);
      std::size_t len = 3;
      while (len < max_len && in[std::size_t(ref) + len] == in[i + len]) ++len;
      flush_literals(out, in + literal_start, in + i);
      const std::size_t off = i - std::size_t(ref) - 1;
      const std::size_t l = len - 2;
      if (l < 7) {
        out.push_back(std::uint8_t((l << 5) | (off >> 8)));
      } else {
        out.push_back(std::uint8_t((7u << 5) | (off >> 8)));
        out.push_back(std::uint8_t(l - 7));
      }
      out.push_back(std::uint8_t(off & 0xff));
      // Index a few positions inside the match so later data can refer to it.
      const std::size_t stop = std::min(i + len, n >= 2 ? n - 2 : 0);
      for (std::size_t j = i + 1; j < stop && j < i + 4; ++j) table[hash3(in + j)] = std::int64_t(j);
      i += len;
      literal_start = i;
    } else {
      ++i;
    }
  }
  flush_literals(out, in + literal_start, in + n);
  return out;
}

bool lzf_decompress(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t expected) {
  std::size_t ip = 0, op = 0;
  while (ip < n) {
    const std::size_t ctrl = in[ip++];
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1;
      if (n - ip >= kMaxLiteral && expected - op >= kMaxLiteral) {
        std::memcpy(out + op, in + ip, kMaxLiteral);  // fixed-size copy (inlined); bytes past len are overwritten later
      } else {
        if (n - ip < len || expected - op < len) return false;
        std::memcpy(out + op, in + ip, len);
      }
      ip += len;
      op += len;
      continue;
    }
    std::size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip >= n) return false;
      len += in[ip++];
    }
    len += 2;
    if (ip >= n) return false;
    const std::size_t off = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
    if (off > op || expected - op < len) return false;
    if (off >= len) {
      std::memcpy(out + op, out + op - off, len);
      op += len;
    } else {
      // Overlapping run: the output repeats with period `off`; copy one period, then double the copied span.
      std::uint8_t* dst = out + op;
      std::memcpy(dst, dst - off, off);
      std::size_t filled = off;
      while (filled < len) {
        const std::size_t n = std::min(filled, len - filled);
        std::memcpy(dst + filled, dst, n);
        filled += n;
      }
      op += len;
    }
  }
  return op == expected;
}

}  // namespace rpk::io::internal
