#include "vrf/parallel/binary_swap.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>
#include <random>

#include "vrf/parallel/local_communicator.h"

namespace vrf::parallel {
namespace {

/// A premultiplied image whose non-transparent pixels form a random rectangle (a block's
/// footprint), alpha in [0, 1), colour = alpha * [0, 1).
RgbaImage randomLayer(int width, int height, std::uint32_t seed) {
  std::mt19937 random(seed);
  auto unit = [&] { return static_cast<float>(random() >> 8) * (1.0f / 16777216.0f); };
  RgbaImage image = RgbaImage::transparent(width, height);
  const int x0 = static_cast<int>(random() % static_cast<unsigned>(width));
  const int y0 = static_cast<int>(random() % static_cast<unsigned>(height));
  const int x1 = x0 + 1 + static_cast<int>(random() % static_cast<unsigned>(width - x0));
  const int y1 = y0 + 1 + static_cast<int>(random() % static_cast<unsigned>(height - y0));
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      float* pixel = &image.rgba[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                                  static_cast<std::size_t>(x)) * 4];
      const float alpha = unit();
      for (int c = 0; c < 3; ++c) pixel[c] = alpha * unit();
      pixel[3] = alpha;
    }
  return image;
}

double maxDifference(const RgbaImage& a, const RgbaImage& b) {
  EXPECT_EQ(a.rgba.size(), b.rgba.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(a.rgba.size(), b.rgba.size()); ++i)
    worst = std::max(worst, std::abs(static_cast<double>(a.rgba[i]) - static_cast<double>(b.rgba[i])));
  return worst;
}

/// A fixed pseudo-random visibility order of `ranks` ranks (rankAtPosition).
std::vector<int> shuffledOrder(int ranks, std::uint32_t seed) {
  std::vector<int> order(static_cast<std::size_t>(ranks));
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(seed));
  return order;
}

struct SwapRun {
  RgbaImage image;
  std::vector<BinarySwapStats> stats;
};

/// Binary swap of randomLayer(rank) over a LocalGroup of `ranks` in `order`.
SwapRun runSwap(int ranks, int width, int height, const std::vector<int>& order) {
  SwapRun run;
  run.stats.resize(static_cast<std::size_t>(ranks));
  std::mutex mutex;
  LocalGroup::run(ranks, [&](Communicator& communicator) {
    const RgbaImage local = randomLayer(width, height, 1000u + static_cast<std::uint32_t>(communicator.rank()));
    BinarySwapResult result = binarySwap(communicator, local, order);
    const std::lock_guard lock(mutex);
    run.stats[static_cast<std::size_t>(communicator.rank())] = result.stats;
    if (communicator.rank() == 0) run.image = std::move(result.image);
    else EXPECT_TRUE(result.image.rgba.empty());
  });
  return run;
}

RgbaImage serialReference(int width, int height, const std::vector<int>& order) {
  std::vector<RgbaImage> layers;
  for (int rank : order) layers.push_back(randomLayer(width, height, 1000u + static_cast<std::uint32_t>(rank)));
  return compositeFrontToBack(layers);
}

TEST(BinarySwap, MatchesSerialFrontToBackCompositeForOneToSixteenRanks) {
  const int width = 37;  // odd sizes: pieces of unequal length, split points mid-row
  const int height = 23;
  for (int ranks = 1; ranks <= 16; ++ranks) {
    SCOPED_TRACE("ranks = " + std::to_string(ranks));
    const std::vector<int> order = shuffledOrder(ranks, static_cast<std::uint32_t>(ranks));
    const SwapRun run = runSwap(ranks, width, height, order);
    const RgbaImage reference = serialReference(width, height, order);
    ASSERT_EQ(run.image.width, width);
    ASSERT_EQ(run.image.height, height);
    EXPECT_LE(maxDifference(run.image, reference), 1e-6);
  }
}

TEST(BinarySwap, OrderMattersSoTheTestCanSeeAWrongOrder) {
  // Guards the test above: the reference in another order differs by far more than 1e-6.
  const std::vector<int> order{2, 0, 3, 1, 4};
  std::vector<int> reversed(order.rbegin(), order.rend());
  const SwapRun run = runSwap(5, 16, 16, order);
  EXPECT_LE(maxDifference(run.image, serialReference(16, 16, order)), 1e-6);
  EXPECT_GT(maxDifference(run.image, serialReference(16, 16, reversed)), 1e-2);
}

TEST(BinarySwap, PowerOfTwoRanksSendHalfThenAQuarterAndSoOn) {
  const int width = 32;
  const int height = 16;  // 512 pixels: every piece splits evenly for up to 16 ranks
  const std::uint64_t imageBytes = 32u * 16u * 16u;
  for (int ranks : {1, 2, 4, 8, 16}) {
    SCOPED_TRACE("ranks = " + std::to_string(ranks));
    const SwapRun run = runSwap(ranks, width, height, shuffledOrder(ranks, 7u));
    const std::uint64_t swap = imageBytes - imageBytes / static_cast<std::uint64_t>(ranks);  // (1 - 1/2^k)
    const std::uint64_t piece = imageBytes / static_cast<std::uint64_t>(ranks);
    for (int rank = 0; rank < ranks; ++rank) {
      const BinarySwapStats& stats = run.stats[static_cast<std::size_t>(rank)];
      EXPECT_EQ(stats.foldBytesSent, 0u);
      EXPECT_EQ(stats.swapBytesSent, swap);
      EXPECT_EQ(stats.gatherBytesSent, rank == 0 ? 0u : piece);
      EXPECT_EQ(stats.ownedPiece.size() * 16u, piece);
      EXPECT_FALSE(stats.foldedAway);
    }
  }
}

TEST(BinarySwap, FoldingSendsOneFullImageFromEachExtraRank) {
  // P = 6: positions 1 and 3 fold into 0 and 2; then 4 ranks swap.
  const std::vector<int> order{5, 3, 0, 4, 1, 2};
  const SwapRun run = runSwap(6, 32, 16, order);
  const std::uint64_t imageBytes = 32u * 16u * 16u;
  for (int position = 0; position < 6; ++position) {
    const int rank = order[static_cast<std::size_t>(position)];
    const BinarySwapStats& stats = run.stats[static_cast<std::size_t>(rank)];
    const bool folds = position == 1 || position == 3;
    EXPECT_EQ(stats.foldedAway, folds) << "position " << position;
    EXPECT_EQ(stats.foldBytesSent, folds ? imageBytes : 0u);
    EXPECT_EQ(stats.swapBytesSent, folds ? 0u : imageBytes * 3 / 4);
    EXPECT_EQ(stats.gatherBytesSent, folds || rank == 0 ? 0u : imageBytes / 4);
    EXPECT_EQ(stats.swapRounds, 2);
  }
}

TEST(BinarySwap, PiecesTileTheImageInBitReversedOrder) {
  EXPECT_EQ(binarySwapPiece(16, 4, 0), (PixelRange{0, 4}));
  EXPECT_EQ(binarySwapPiece(16, 4, 1), (PixelRange{8, 12}));  // bit 0 picks the upper half first
  EXPECT_EQ(binarySwapPiece(16, 4, 2), (PixelRange{4, 8}));
  EXPECT_EQ(binarySwapPiece(16, 4, 3), (PixelRange{12, 16}));
  for (int participants : {1, 2, 8, 16}) {
    std::vector<int> cover(21, 0);
    for (int i = 0; i < participants; ++i) {
      const PixelRange piece = binarySwapPiece(21, participants, i);
      for (std::size_t p = piece.begin; p < piece.end; ++p) ++cover[p];
    }
    EXPECT_EQ(std::count(cover.begin(), cover.end(), 1), 21) << participants;
  }
  EXPECT_EQ(largestPowerOfTwoAtMost(1), 1);
  EXPECT_EQ(largestPowerOfTwoAtMost(7), 4);
  EXPECT_EQ(largestPowerOfTwoAtMost(8), 8);
  EXPECT_EQ(largestPowerOfTwoAtMost(15), 8);
}

TEST(BinarySwap, ImagesSmallerThanTheRankCountStillComposite) {
  const std::vector<int> order = shuffledOrder(11, 3u);
  const SwapRun run = runSwap(11, 3, 1, order);  // 3 pixels over 8 swap ranks: empty pieces
  EXPECT_LE(maxDifference(run.image, serialReference(3, 1, order)), 1e-6);
}

TEST(BinarySwap, OwnPositionOverloadGathersTheOrder) {
  const std::vector<int> order{3, 1, 4, 0, 2};
  RgbaImage image;
  LocalGroup::run(5, [&](Communicator& communicator) {
    const int position = static_cast<int>(std::find(order.begin(), order.end(), communicator.rank()) - order.begin());
    BinarySwapResult result = binarySwap(communicator, randomLayer(9, 7, 1000u + static_cast<std::uint32_t>(communicator.rank())), position);
    if (communicator.rank() == 0) image = std::move(result.image);
  });
  EXPECT_LE(maxDifference(image, serialReference(9, 7, order)), 1e-6);
}

TEST(BinarySwap, RejectsABadOrderOnEveryRank) {
  EXPECT_THROW(LocalGroup::run(3, [](Communicator& communicator) {
                 binarySwap(communicator, RgbaImage::transparent(4, 4), std::vector<int>{0, 1, 1});
               }),
               InternalError);
  EXPECT_THROW(LocalGroup::run(3, [](Communicator& communicator) {
                 binarySwap(communicator, RgbaImage::transparent(4, 4), 0);  // all claim position 0
               }),
               InternalError);
}

TEST(BinarySwap, RejectsImagesOfDifferentSizes) {
  EXPECT_THROW(LocalGroup::run(2, [](Communicator& communicator) {
                 binarySwap(communicator, RgbaImage::transparent(4, 4 + communicator.rank()),
                            std::vector<int>{0, 1});
               }),
               InternalError);
}

}  // namespace
}  // namespace vrf::parallel
