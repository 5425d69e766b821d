#pragma once
/// \file "Send each cell to every block it overlaps, with a margin" (in the spirit of DIY's
/// algorithms.hpp): every rank holds some cells, the ranks share a k-d decomposition with one
/// block per rank, and each cell goes to every rank whose block, grown by `margin` on all sides,
/// overlaps the cell's box (touching counts). The caller says what a cell is through two
/// callables, its box and how a set of cells is packed into a message, so the algorithm knows
/// nothing of meshes; the delivery is one all-to-all over parallel::Communicator.

#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "vrf/core/types.h"
#include "vrf/parallel/communicator.h"
#include "vrf/parallel/kd_decomposition.h"

namespace vrf::distributed {

/// `box` grown by `margin` (>= 0) on every side, rounded to float as the boxes are.
Bounds3f grownBox(const Bounds3f& box, double margin);

/// Closed boxes: touching faces overlap.
bool boxesOverlap(const Bounds3f& a, const Bounds3f& b);

/// The blocks of `blocks` whose box grown by `margin` overlaps `box`, into `out` (cleared first),
/// found by a walk down the k-d tree (a node's box contains its leaves' boxes).
void blocksNear(const parallel::KdDecomposition& blocks, const Bounds3f& box, double margin, std::vector<int>& out);

/// For every block, the indices (ascending) of the cells 0 .. cellCount-1 it must receive:
/// boxOf(i) -> Bounds3f is cell i's box.
template <class BoxOf>
std::vector<std::vector<std::uint32_t>> routeCells(const parallel::KdDecomposition& blocks, std::size_t cellCount,
                                                   BoxOf&& boxOf, double margin) {
  std::vector<std::vector<std::uint32_t>> cellsFor(static_cast<std::size_t>(blocks.blockCount()));
  std::vector<int> near;
  for (std::size_t c = 0; c < cellCount; ++c) {
    blocksNear(blocks, boxOf(c), margin, near);
    for (const int b : near) cellsFor[static_cast<std::size_t>(b)].push_back(static_cast<std::uint32_t>(c));
  }
  return cellsFor;
}

/// Collective: routes this rank's cells (routeCells), packs each non-empty destination list with
/// pack(block, std::span<const std::uint32_t> cells) -> std::vector<std::byte>, calls packed()
/// once every message is built (the caller may free its cells there, before the exchange, to
/// keep the peak memory at the messages), and delivers all messages in one all-to-all with `tag`.
/// Returns the messages this rank received, indexed by source rank (empty: nothing from there).
/// Block b is rank b: InternalError unless the decomposition has comm.size() blocks.
template <class BoxOf, class Pack, class Packed>
std::vector<std::vector<std::byte>> exchangeCells(parallel::Communicator& comm, const parallel::KdDecomposition& blocks,
                                                  std::size_t cellCount, BoxOf&& boxOf, double margin, Pack&& pack,
                                                  Packed&& packed, int tag);

/// The same without the `packed` step.
template <class BoxOf, class Pack>
std::vector<std::vector<std::byte>> exchangeCells(parallel::Communicator& comm, const parallel::KdDecomposition& blocks,
                                                  std::size_t cellCount, BoxOf&& boxOf, double margin, Pack&& pack,
                                                  int tag) {
  return exchangeCells(comm, blocks, cellCount, std::forward<BoxOf>(boxOf), margin, std::forward<Pack>(pack), [] {},
                       tag);
}

/// InternalError unless `blocks` has one block per rank of `comm`.
void checkOneBlockPerRank(const parallel::KdDecomposition& blocks, const parallel::Communicator& comm);

template <class BoxOf, class Pack, class Packed>
std::vector<std::vector<std::byte>> exchangeCells(parallel::Communicator& comm, const parallel::KdDecomposition& blocks,
                                                  std::size_t cellCount, BoxOf&& boxOf, double margin, Pack&& pack,
                                                  Packed&& packed, int tag) {
  checkOneBlockPerRank(blocks, comm);
  std::vector<std::vector<std::byte>> outgoing(static_cast<std::size_t>(comm.size()));
  {
    const std::vector<std::vector<std::uint32_t>> cellsFor = routeCells(blocks, cellCount, boxOf, margin);
    for (std::size_t b = 0; b < cellsFor.size(); ++b)
      if (!cellsFor[b].empty()) outgoing[b] = pack(static_cast<int>(b), std::span<const std::uint32_t>(cellsFor[b]));
  }
  packed();
  return comm.alltoall(std::move(outgoing), tag);
}

}  // namespace vrf::distributed
