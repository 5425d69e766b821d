#pragma once
/// \file Binary-swap compositing (Ma, Painter, Hansen, Krogh 1994) over a Communicator, in the
/// ordered form IceT uses: ranks are arranged by their position in the visibility order (0 =
/// front) and position j pairs with j ^ 2^s in round s, so partners are always adjacent,
/// already-composited runs of the order and the front run is blended on top. A count P that is
/// not a power of two is folded first: for the P - 2^k first pairs (2i, 2i+1), position 2i+1
/// sends its whole image to 2i, which composites it behind its own and goes on alone. After the
/// swap each remaining rank owns one piece of the image, and the pieces are gathered on rank 0.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "vrf/parallel/communicator.h"
#include "vrf/parallel/compositing.h"

namespace vrf::parallel {

/// A half-open range [begin, end) of pixel indices (row-major).
struct PixelRange {
  std::size_t begin = 0;
  std::size_t end = 0;

  /// end - begin.
  std::size_t size() const { return end - begin; }
  /// Equality for tests.
  bool operator==(const PixelRange&) const = default;
};

/// What binarySwap() did on this rank.
struct BinarySwapStats {
  std::uint64_t foldBytesSent = 0;       ///< bytes sent in the folding round (0 or a full image)
  std::uint64_t swapBytesSent = 0;       ///< bytes sent in the swap rounds
  std::uint64_t gatherBytesSent = 0;     ///< bytes sent to rank 0 in the final gather
  int swapRounds = 0;                    ///< log2 of the largest power of two <= P
  bool foldedAway = false;               ///< true when this rank handed its image over and stopped
  PixelRange ownedPiece;                 ///< the fully composited piece this rank held (may be empty)
};

/// The outcome on one rank.
struct BinarySwapResult {
  RgbaImage image;        ///< the composited full image on rank 0; empty (0 x 0) on other ranks
  BinarySwapStats stats;  ///< this rank's traffic
};

/// Composites every rank's full-size premultiplied image `local` (transparent outside its block)
/// in the visibility order `rankAtPosition` (rankAtPosition[i] = the rank at position i, front
/// first; the same permutation of 0..P-1 on every rank). Collective. InternalError when the
/// order is not a permutation or the image sizes differ between ranks.
BinarySwapResult binarySwap(Communicator& communicator, const RgbaImage& local,
                            std::span<const int> rankAtPosition);

/// binarySwap() where each rank knows only its own position `orderRank` in the visibility order;
/// the full order is gathered first (one allreduce).
BinarySwapResult binarySwap(Communicator& communicator, const RgbaImage& local, int orderRank);

/// The largest power of two that is <= `count` (count >= 1).
int largestPowerOfTwoAtMost(int count);

/// The piece of [0, pixelCount) that index `index` of `participants` (a power of two) owns after
/// the swap rounds: each round halves the range, index bit 2^s choosing the upper half in round s.
PixelRange binarySwapPiece(std::size_t pixelCount, int participants, int index);

}  // namespace vrf::parallel
