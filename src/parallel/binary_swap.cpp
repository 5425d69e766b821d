#include "vrf/parallel/binary_swap.h"

#include <algorithm>
#include <string>

namespace vrf::parallel {
namespace {

constexpr int kFoldTag = 1;
constexpr int kFirstSwapTag = 2;  // round s uses kFirstSwapTag + s
constexpr int kGatherTag = 100;

/// Who takes part in the swap rounds after folding: 2^k ranks, in visibility order.
struct FoldPlan {
  int participants = 1;
  std::vector<int> rankAtIndex;  // communicator rank of each swap participant, in order
};

FoldPlan planFold(std::span<const int> rankAtPosition) {
  const int count = static_cast<int>(rankAtPosition.size());
  FoldPlan plan;
  plan.participants = largestPowerOfTwoAtMost(count);
  const int pairs = count - plan.participants;  // pairs (2i, 2i+1) that merge into 2i
  for (int position = 0; position < count; ++position) {
    const bool handsOver = position < 2 * pairs && position % 2 == 1;
    if (!handsOver) plan.rankAtIndex.push_back(rankAtPosition[static_cast<std::size_t>(position)]);
  }
  return plan;
}

void checkOrder(const Communicator& communicator, std::span<const int> rankAtPosition) {
  const int size = communicator.size();
  std::vector<bool> seen(static_cast<std::size_t>(size), false);
  bool valid = static_cast<int>(rankAtPosition.size()) == size;
  for (int rank : rankAtPosition) {
    if (!valid || rank < 0 || rank >= size || seen[static_cast<std::size_t>(rank)]) {
      valid = false;
      break;
    }
    seen[static_cast<std::size_t>(rank)] = true;
  }
  if (!valid)
    throw InternalError("binarySwap: the visibility order is not a permutation of the " +
                        std::to_string(size) + " ranks");
}

/// Every rank must bring an image of the same size, or the pieces would not line up.
void checkSameSize(Communicator& communicator, const RgbaImage& local) {
  if (local.rgba.size() != local.pixelCount() * RgbaImage::kChannels)
    throw InternalError("binarySwap: RGBA buffer does not match its size");
  std::uint64_t low[2] = {static_cast<std::uint64_t>(local.width),
                          static_cast<std::uint64_t>(local.height)};
  std::uint64_t high[2] = {low[0], low[1]};
  communicator.allreduce(std::span<std::uint64_t>(low), ReduceOp::Min);
  communicator.allreduce(std::span<std::uint64_t>(high), ReduceOp::Max);
  if (low[0] != high[0] || low[1] != high[1])
    throw InternalError("binarySwap: ranks hold images of different sizes");
}

int positionOf(int rank, std::span<const int> order) {
  return static_cast<int>(std::find(order.begin(), order.end(), rank) - order.begin());
}

/// The folding round: returns false when this rank handed its image over and is done.
bool fold(Communicator& communicator, RgbaImage& work, std::span<const int> rankAtPosition,
          int participants) {
  const int position = positionOf(communicator.rank(), rankAtPosition);
  const int pairs = static_cast<int>(rankAtPosition.size()) - participants;
  if (position >= 2 * pairs) return true;
  if (position % 2 == 1) {
    communicator.sendFloats(rankAtPosition[static_cast<std::size_t>(position - 1)], kFoldTag,
                            work.rgba);
    return false;
  }
  std::vector<float> behind(work.rgba.size());
  communicator.receiveFloats(rankAtPosition[static_cast<std::size_t>(position + 1)], kFoldTag,
                             behind);
  over(work.rgba, behind, work.rgba);  // the partner is the next position: behind this one
  return true;
}

/// The swap rounds among 2^k participants; returns the piece this rank ends up owning.
PixelRange swapRounds(Communicator& communicator, RgbaImage& work, const FoldPlan& plan,
                      int index) {
  PixelRange piece{0, work.pixelCount()};
  std::vector<float> incoming;
  for (int bit = 1, round = 0; bit < plan.participants; bit <<= 1, ++round) {
    const int partner = plan.rankAtIndex[static_cast<std::size_t>(index ^ bit)];
    const bool front = (index & bit) == 0;  // the lower run of the order is in front
    const std::size_t middle = piece.begin + piece.size() / 2;
    const PixelRange keep = front ? PixelRange{piece.begin, middle} : PixelRange{middle, piece.end};
    const PixelRange give = front ? PixelRange{middle, piece.end} : PixelRange{piece.begin, middle};
    incoming.resize(keep.size() * RgbaImage::kChannels);
    communicator.exchangeFloats(partner, kFirstSwapTag + round, work.pixels(give.begin, give.end),
                                incoming);
    const std::span<float> mine = work.pixels(keep.begin, keep.end);
    if (front)
      over(mine, incoming, mine);
    else
      over(incoming, mine, mine);
    piece = keep;
  }
  return piece;
}

/// Sends every participant's piece to rank 0, which assembles the full image.
RgbaImage gather(Communicator& communicator, const RgbaImage& work, const FoldPlan& plan,
                 int index, PixelRange piece) {
  if (communicator.rank() != 0) {
    if (index >= 0) communicator.sendFloats(0, kGatherTag, work.pixels(piece.begin, piece.end));
    return RgbaImage{};
  }
  RgbaImage result = RgbaImage::transparent(work.width, work.height);
  for (int other = 0; other < plan.participants; ++other) {
    const int rank = plan.rankAtIndex[static_cast<std::size_t>(other)];
    const PixelRange range = binarySwapPiece(work.pixelCount(), plan.participants, other);
    const std::span<float> target = result.pixels(range.begin, range.end);
    if (rank == 0) {
      const std::span<const float> own = work.pixels(range.begin, range.end);
      std::copy(own.begin(), own.end(), target.begin());
    } else {
      communicator.receiveFloats(rank, kGatherTag, target);
    }
  }
  return result;
}

}  // namespace

int largestPowerOfTwoAtMost(int count) {
  if (count < 1) throw InternalError("largestPowerOfTwoAtMost: count < 1");
  int power = 1;
  while (power <= count / 2) power *= 2;
  return power;
}

PixelRange binarySwapPiece(std::size_t pixelCount, int participants, int index) {
  PixelRange piece{0, pixelCount};
  for (int bit = 1; bit < participants; bit <<= 1) {
    const std::size_t middle = piece.begin + piece.size() / 2;
    piece = (index & bit) == 0 ? PixelRange{piece.begin, middle} : PixelRange{middle, piece.end};
  }
  return piece;
}

BinarySwapResult binarySwap(Communicator& communicator, const RgbaImage& local,
                            std::span<const int> rankAtPosition) {
  checkOrder(communicator, rankAtPosition);
  checkSameSize(communicator, local);
  const FoldPlan plan = planFold(rankAtPosition);
  BinarySwapResult result;
  BinarySwapStats& stats = result.stats;
  for (int bit = 1; bit < plan.participants; bit <<= 1) ++stats.swapRounds;

  RgbaImage work = local;
  std::uint64_t before = communicator.bytesSent();
  const bool stays = fold(communicator, work, rankAtPosition, plan.participants);
  stats.foldBytesSent = communicator.bytesSent() - before;
  stats.foldedAway = !stays;

  const int index = stays ? positionOf(communicator.rank(), plan.rankAtIndex) : -1;
  before = communicator.bytesSent();
  if (stays) stats.ownedPiece = swapRounds(communicator, work, plan, index);
  stats.swapBytesSent = communicator.bytesSent() - before;

  before = communicator.bytesSent();
  result.image = gather(communicator, work, plan, index, stats.ownedPiece);
  stats.gatherBytesSent = communicator.bytesSent() - before;
  return result;
}

BinarySwapResult binarySwap(Communicator& communicator, const RgbaImage& local, int orderRank) {
  // Allgather by sum: every rank writes its rank into its own slot of a zeroed vector. Slots hold
  // rank + 1 so that an unclaimed slot (a repeated orderRank) is visible as 0.
  const int size = communicator.size();
  std::vector<std::uint64_t> slots(static_cast<std::size_t>(size), 0);
  const bool inRange = orderRank >= 0 && orderRank < size;
  if (inRange) slots[static_cast<std::size_t>(orderRank)] = static_cast<std::uint64_t>(communicator.rank()) + 1;
  communicator.allreduce(std::span<std::uint64_t>(slots), ReduceOp::Sum);
  std::vector<int> order(static_cast<std::size_t>(size), -1);
  for (std::size_t i = 0; i < slots.size(); ++i)
    if (slots[i] >= 1 && slots[i] <= static_cast<std::uint64_t>(size)) order[i] = static_cast<int>(slots[i] - 1);
  return binarySwap(communicator, local, order);
}

}  // namespace vrf::parallel
