#pragma once
/// \file Internal to the io module: inflating one vtkZLibDataCompressor block.

#include <cstddef>
#include <cstdint>
#include <span>

namespace vrf::io::detail {

/// Deflate cannot expand one input byte into more than 1032 output bytes (a 258-byte match
/// coded in about two bits), so a block that claims more is rejected before any allocation.
inline constexpr std::uint64_t kMaxZlibRatio = 1032;

/// The most bytes `compressedBytes` of zlib data can inflate to (with slack for tiny blocks).
inline constexpr std::uint64_t maxInflatedSize(std::uint64_t compressedBytes) {
  return compressedBytes * kMaxZlibRatio + 64;
}

/// Inflates one zlib stream (with libdeflate, thread-safe) into `out`, which must be exactly its uncompressed size; throws
/// DecodeError (base64.h) if the data is corrupt or inflates to a different size.
void inflateBlock(std::span<const std::uint8_t> compressed, std::span<std::uint8_t> out);

}  // namespace vrf::io::detail
