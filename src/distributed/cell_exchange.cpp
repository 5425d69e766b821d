#include "vrf/distributed/cell_exchange.h"

#include <string>

#include "vrf/core/error.h"

namespace vrf::distributed {

Bounds3f grownBox(const Bounds3f& box, double margin) {
  Bounds3f grown = box;
  const auto m = static_cast<float>(margin);
  grown.lower.array() -= m;
  grown.upper.array() += m;
  return grown;
}

bool boxesOverlap(const Bounds3f& a, const Bounds3f& b) {
  return (a.lower.array() <= b.upper.array()).all() && (b.lower.array() <= a.upper.array()).all();
}

void blocksNear(const parallel::KdDecomposition& blocks, const Bounds3f& box, double margin, std::vector<int>& out) {
  out.clear();
  const std::vector<parallel::KdNode>& nodes = blocks.nodes();
  // The tree is balanced by weight, so its depth is about log2(P); 128 levels is never reached.
  constexpr int kStackDepth = 128;
  int stack[kStackDepth];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const parallel::KdNode& node = nodes[static_cast<std::size_t>(stack[--top])];
    if (!boxesOverlap(grownBox(node.box, margin), box)) continue;
    if (node.isLeaf()) {
      out.push_back(node.firstBlock);
    } else if (top + 2 <= kStackDepth) {
      stack[top++] = node.upper;
      stack[top++] = node.lower;
    } else {
      throw InternalError("cell exchange: k-d tree deeper than expected");
    }
  }
}

void checkOneBlockPerRank(const parallel::KdDecomposition& blocks, const parallel::Communicator& comm) {
  if (blocks.blockCount() != comm.size())
    throw InternalError("cell exchange: " + std::to_string(blocks.blockCount()) + " blocks for " +
                        std::to_string(comm.size()) + " ranks");
}

}  // namespace vrf::distributed
