#pragma once
/// \file A k-d decomposition of weighted points (cell centroids) into P axis-aligned boxes, for
/// any P: each node splits its points along their longest axis so that the lower side gets
/// floor(P/2)/P of the weight and the upper side the rest, at a plane halfway between two
/// distinct coordinates (so cells whose centroids share a plane are never separated). The tree
/// gives a front-to-back order of the boxes for any camera, which binary swap composites in.

#include <cstddef>
#include <span>
#include <vector>

#include "vrf/core/types.h"

namespace vrf::parallel {

/// One node of the k-d tree. Interior nodes have two children: `lower` holds the points with
/// coordinate[axis] < split, `upper` the others.
struct KdNode {
  Bounds3f box;        ///< the region of space this node covers
  int axis = -1;       ///< split axis (0, 1, 2); -1 for a leaf
  float split = 0.0f;  ///< split coordinate along `axis`
  int lower = -1;      ///< child node index below the plane; -1 for a leaf
  int upper = -1;      ///< child node index above the plane; -1 for a leaf
  int firstBlock = 0;  ///< blocks under this node are [firstBlock, firstBlock + blockCount)
  int blockCount = 1;  ///< number of leaves under this node
  /// True for a leaf (one block, whose id is firstBlock).
  bool isLeaf() const { return axis < 0; }
};

/// The decomposition: the tree, one box per block and the block of every input point.
class KdDecomposition {
 public:
  /// Splits `points` (weights: one per point, >= 0, or empty for 1 each) into `blocks` >= 1 boxes
  /// covering `domain`, or the bounds of the points when `domain` is empty. InternalError on bad
  /// arguments (weights of the wrong length, negative or not finite; blocks < 1).
  KdDecomposition(std::span<const Vec3f> points, std::span<const double> weights, int blocks,
                  const Bounds3f& domain = Bounds3f{});

  /// The number of blocks P.
  int blockCount() const { return static_cast<int>(boxes_.size()); }
  /// The tree; nodes()[0] is the root. Leaves are numbered left (lower) to right.
  const std::vector<KdNode>& nodes() const { return nodes_; }
  /// The box of each block; together they partition the domain.
  const std::vector<Bounds3f>& boxes() const { return boxes_; }
  /// The block of each input point, in input order.
  const std::vector<int>& pointBlocks() const { return pointBlocks_; }
  /// The number of points in each block.
  std::vector<std::size_t> blockPointCounts() const;
  /// The summed weight of each block.
  std::vector<double> blockWeights() const { return blockWeights_; }

  /// The block whose box holds `point` by the tree's rule (coordinate < split goes lower); points
  /// outside the domain go to the nearest side.
  int locate(const Vec3f& point) const;

  /// Blocks front to back for a perspective camera at `eye` (inside or outside the domain).
  std::vector<int> visibilityOrder(const Vec3f& eye) const;
  /// Blocks front to back for an orthographic camera looking along `viewDirection`.
  std::vector<int> visibilityOrderOrthographic(const Vec3f& viewDirection) const;

 private:
  std::vector<KdNode> nodes_;
  std::vector<Bounds3f> boxes_;
  std::vector<int> pointBlocks_;
  std::vector<double> blockWeights_;
};

}  // namespace vrf::parallel
