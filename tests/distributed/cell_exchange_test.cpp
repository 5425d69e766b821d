// The cell exchange over in-process ranks: eight unit cells in a row along x, split by the k-d
// decomposition into two blocks at x = 4; each cell reaches every rank whose block grown by the
// margin overlaps it (touching counts), from the rank that held it, with one all-to-all.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <cstdint>
#include <mutex>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/distributed/cell_exchange.h"
#include "vrf/parallel/kd_decomposition.h"
#include "vrf/parallel/local_communicator.h"

namespace {

using namespace vrf;

/// Cell i is the unit cube [i, i+1] x [0, 1] x [0, 1].
Bounds3f unitCell(std::uint32_t i) {
  Bounds3f b;
  b.lower = Vec3f(static_cast<float>(i), 0.0f, 0.0f);
  b.upper = Vec3f(static_cast<float>(i) + 1.0f, 1.0f, 1.0f);
  return b;
}

Bounds3f cellBox(std::size_t i) { return unitCell(static_cast<std::uint32_t>(i)); }

parallel::KdDecomposition rowOfCells(int blocks) {
  std::vector<Vec3f> centroids;
  for (std::uint32_t i = 0; i < 8; ++i) centroids.emplace_back(static_cast<float>(i) + 0.5f, 0.5f, 0.5f);
  Bounds3f domain;
  domain.lower = Vec3f(0.0f, 0.0f, 0.0f);
  domain.upper = Vec3f(8.0f, 1.0f, 1.0f);
  return parallel::KdDecomposition(centroids, {}, blocks, domain);
}

TEST(CellExchange, BlocksNearFindsTheBlocksOfTheGrownBoxesInOrder) {
  const parallel::KdDecomposition kd = rowOfCells(2);
  ASSERT_EQ(kd.boxes()[0].upper.x(), 4.0f);  // the premise of the expectations below
  std::vector<int> near;
  distributed::blocksNear(kd, unitCell(1), 0.0, near);
  EXPECT_EQ(near, std::vector<int>{0});
  distributed::blocksNear(kd, unitCell(3), 0.0, near);  // touches x = 4
  EXPECT_EQ(near, (std::vector<int>{0, 1}));
  distributed::blocksNear(kd, unitCell(5), 0.9, near);  // 5 > 4 + 0.9
  EXPECT_EQ(near, std::vector<int>{1});
  distributed::blocksNear(kd, unitCell(5), 1.0, near);
  EXPECT_EQ(near, (std::vector<int>{0, 1}));
}

TEST(CellExchange, EachCellReachesEveryRankWhoseGrownBlockItOverlaps) {
  // Rank 0 holds the even cells, rank 1 the odd ones; margin 1.2: block 0 grown is x <= 5.2
  // (cells 0..5), block 1 grown is x >= 2.8 (cells 2..7).
  std::mutex mutex;
  std::vector<std::vector<std::vector<std::uint32_t>>> received(2);  // [rank][from] = cells
  std::atomic<int> packedCalls{0};
  parallel::LocalGroup::run(2, [&](parallel::Communicator& comm) {
    const parallel::KdDecomposition kd = rowOfCells(2);
    std::vector<std::uint32_t> mine;
    for (std::uint32_t i = static_cast<std::uint32_t>(comm.rank()); i < 8; i += 2) mine.push_back(i);
    bool packed = false;
    const std::vector<std::vector<std::byte>> incoming = distributed::exchangeCells(
        comm, kd, mine.size(), [&](std::size_t c) { return unitCell(mine[c]); }, 1.2,
        [&](int, std::span<const std::uint32_t> cells) {
          EXPECT_FALSE(packed) << "pack after packed()";
          std::vector<std::uint32_t> ids;
          for (const std::uint32_t c : cells) ids.push_back(mine[c]);
          const auto bytes = std::as_bytes(std::span<const std::uint32_t>(ids));
          return std::vector<std::byte>(bytes.begin(), bytes.end());
        },
        [&] {
          packed = true;
          ++packedCalls;
        },
        7);
    ASSERT_EQ(incoming.size(), 2u);
    std::lock_guard lock(mutex);
    auto& mineReceived = received[static_cast<std::size_t>(comm.rank())];
    for (const std::vector<std::byte>& message : incoming) {
      std::vector<std::uint32_t> ids(message.size() / sizeof(std::uint32_t));
      std::memcpy(ids.data(), message.data(), message.size());
      mineReceived.push_back(ids);
    }
  });
  EXPECT_EQ(packedCalls.load(), 2);
  EXPECT_EQ(received[0][0], (std::vector<std::uint32_t>{0, 2, 4}));
  EXPECT_EQ(received[0][1], (std::vector<std::uint32_t>{1, 3, 5}));
  EXPECT_EQ(received[1][0], (std::vector<std::uint32_t>{2, 4, 6}));
  EXPECT_EQ(received[1][1], (std::vector<std::uint32_t>{3, 5, 7}));
}

TEST(CellExchange, OneRankKeepsEverythingAndABlockCountOtherThanTheRanksIsRejected) {
  parallel::LocalGroup::run(1, [&](parallel::Communicator& comm) {
    const parallel::KdDecomposition one = rowOfCells(1);
    const auto routes = distributed::routeCells(one, 8, cellBox, 0.0);
    ASSERT_EQ(routes.size(), 1u);
    EXPECT_EQ(routes[0].size(), 8u);
    const parallel::KdDecomposition two = rowOfCells(2);
    EXPECT_THROW((void)distributed::exchangeCells(
                     comm, two, 8, cellBox, 0.0,
                     [](int, std::span<const std::uint32_t>) { return std::vector<std::byte>{}; }, 7),
                 InternalError);
  });
}

}  // namespace
