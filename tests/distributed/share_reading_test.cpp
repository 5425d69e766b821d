// A generator's shares against the whole generated mesh: for every rank count the shares hold
// exactly the cells of their index ranges, with the whole mesh's corners (through the global node
// ids, ascending and each used), coordinates and velocities. P = 1 and a few ranks number the
// nodes through a table over the share's id range; one cell per rank spans more ids than it has
// corners (a layer of the annulus), so that share takes the sorting path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "vrf/distributed/share_reading.h"
#include "vrf/gen/generator.h"

namespace {

using namespace vrf;

TEST(ShareReading, GeneratorSharesAreTheWholeMeshCutByCellRange) {
  gen::GenerateOptions options;
  options.flow = "taylor-vortex";
  options.resolution = std::array<int, 3>{4, 10, 6};
  options.jitter = 0.1;
  const mesh::HexMesh whole = gen::generateMesh(options);
  ASSERT_EQ(whole.cellCount(), 240u);
  const mesh::DataArray* wholeVelocity = whole.pointData.find("velocity");
  ASSERT_NE(wholeVelocity, nullptr);
  distributed::ShareSource source;
  source.generator = options;
  for (const int ranks : {1, 2, 3, 7, 240}) {
    std::size_t cells = 0;
    for (int rank = 0; rank < ranks; ++rank) {
      SCOPED_TRACE("rank " + std::to_string(rank) + " of " + std::to_string(ranks));
      const distributed::Share share = distributed::readShare(source, rank, ranks);
      const auto [first, last] = distributed::shareRange(whole.cellCount(), rank, ranks);
      ASSERT_EQ(share.pieces.size(), 1u);
      const mesh::HexMesh& part = share.pieces.front();
      ASSERT_TRUE(share.hasIds);
      ASSERT_EQ(part.cellCount(), last - first);
      ASSERT_EQ(part.globalNodeIds.size(), part.nodeCount());
      EXPECT_TRUE(std::is_sorted(part.globalNodeIds.begin(), part.globalNodeIds.end()));
      EXPECT_EQ(std::adjacent_find(part.globalNodeIds.begin(), part.globalNodeIds.end()), part.globalNodeIds.end());
      std::vector<bool> used(part.nodeCount(), false);
      for (std::size_t c = 0; c < part.cellCount(); ++c)
        for (std::size_t k = 0; k < 8; ++k) {
          const mesh::NodeId local = part.cells[c][k];
          ASSERT_LT(local, part.nodeCount());
          used[local] = true;
          EXPECT_EQ(part.globalNodeIds[local], static_cast<std::int64_t>(whole.cells[first + c][k])) << c << " " << k;
        }
      EXPECT_TRUE(std::all_of(used.begin(), used.end(), [](bool u) { return u; }));
      const mesh::DataArray* velocity = part.pointData.find("velocity");
      ASSERT_NE(velocity, nullptr);
      for (std::size_t n = 0; n < part.nodeCount(); ++n) {
        const auto id = static_cast<std::size_t>(part.globalNodeIds[n]);
        EXPECT_EQ(part.points[n], whole.points[id]);
        for (std::size_t c = 0; c < 3; ++c) EXPECT_EQ(velocity->values[3 * n + c], wholeVelocity->values[3 * id + c]);
      }
      cells += part.cellCount();
    }
    EXPECT_EQ(cells, whole.cellCount());
  }
}

}  // namespace
