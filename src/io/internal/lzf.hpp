#pragma once
// LZF compression as used by PCD "binary_compressed" (Lehmann's LZF format): a stream of literal runs
// (control byte 000LLLLL, then L+1 bytes) and back references (control LLLOOOOO [extra length byte
// when LLL = 7] then the low offset byte; copy length+2 bytes from offset+1 bytes back).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rpk::io::internal {

/// Compresses `size` bytes. The result may be larger than the input for incompressible data.
std::vector<std::uint8_t> lzf_compress(const std::uint8_t* data, std::size_t size);

/// Decompresses into exactly `expected_size` bytes. Returns false on a malformed stream (reference
/// before the start, output overrun, input ending mid-token) or when the output size differs.
bool lzf_decompress(const std::uint8_t* data, std::size_t size, std::uint8_t* out, std::size_t expected_size);

}  // namespace rpk::io::internal
