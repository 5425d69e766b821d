#include "vrf/parallel/kd_decomposition.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

#include "vrf/core/error.h"

namespace vrf::parallel {
namespace {

/// A chosen split: the plane and how many of the sorted points fall below it.
struct Split {
  int axis = -1;
  float plane = 0.0f;
  std::size_t lowerCount = 0;
};

class Builder {
 public:
  Builder(std::span<const Vec3f> points, std::span<const double> weights,
          std::vector<KdNode>& nodes, std::vector<Bounds3f>& boxes, std::vector<int>& pointBlocks)
      : points_(points), weights_(weights), nodes_(nodes), boxes_(boxes), pointBlocks_(pointBlocks) {}

  /// Builds the subtree of the points order[begin, end) inside `box`; returns its node index.
  int build(std::vector<std::uint32_t>& order, std::size_t begin, std::size_t end, int blocks,
            int firstBlock, const Bounds3f& box) {
    const int index = static_cast<int>(nodes_.size());
    nodes_.push_back(KdNode{box, -1, 0.0f, -1, -1, firstBlock, blocks});
    if (blocks == 1) {
      boxes_[static_cast<std::size_t>(firstBlock)] = box;
      for (std::size_t i = begin; i < end; ++i) pointBlocks_[order[i]] = firstBlock;
      return index;
    }
    const int lowerBlocks = blocks / 2;
    const double fraction = static_cast<double>(lowerBlocks) / static_cast<double>(blocks);
    const Split split = chooseSplit(order, begin, end, fraction, box);
    Bounds3f lowerBox = box;
    Bounds3f upperBox = box;
    lowerBox.upper[split.axis] = split.plane;
    upperBox.lower[split.axis] = split.plane;
    const std::size_t middle = begin + split.lowerCount;
    const int lower = build(order, begin, middle, lowerBlocks, firstBlock, lowerBox);
    const int upper = build(order, middle, end, blocks - lowerBlocks, firstBlock + lowerBlocks,
                            upperBox);
    KdNode& node = nodes_[static_cast<std::size_t>(index)];
    node.axis = split.axis;
    node.split = split.plane;
    node.lower = lower;
    node.upper = upper;
    return index;
  }

 private:
  double weight(std::uint32_t point) const { return weights_.empty() ? 1.0 : weights_[point]; }
  float coordinate(std::uint32_t point, int axis) const { return points_[point][axis]; }

  /// Sorts order[begin, end) along `axis` (ties by index, so the result is deterministic).
  void sortAlong(std::vector<std::uint32_t>& order, std::size_t begin, std::size_t end, int axis) const {
    std::sort(order.begin() + static_cast<std::ptrdiff_t>(begin),
              order.begin() + static_cast<std::ptrdiff_t>(end),
              [&](std::uint32_t a, std::uint32_t b) {
                const float ca = coordinate(a, axis);
                const float cb = coordinate(b, axis);
                return ca < cb || (ca == cb && a < b);
              });
  }

  /// Axes by decreasing extent of the points (or of the box when there are fewer than two).
  std::array<int, 3> axesByExtent(const std::vector<std::uint32_t>& order, std::size_t begin,
                                  std::size_t end, const Bounds3f& box) const {
    Bounds3f bounds;
    for (std::size_t i = begin; i < end; ++i) bounds.extend(points_[order[i]]);
    const Vec3f extent = end - begin >= 2 ? Vec3f(bounds.upper - bounds.lower) : Vec3f(box.upper - box.lower);
    std::array<int, 3> axes{0, 1, 2};
    std::stable_sort(axes.begin(), axes.end(), [&](int a, int b) { return extent[a] > extent[b]; });
    return axes;
  }

  /// The best plane along `axis` between two distinct coordinates, by how close the lower weight
  /// comes to `target`; lowerCount == 0 when all coordinates are equal.
  Split bestGap(std::vector<std::uint32_t>& order, std::size_t begin, std::size_t end, int axis,
                double target) const {
    sortAlong(order, begin, end, axis);
    Split best{axis, 0.0f, 0};
    double bestMiss = std::numeric_limits<double>::infinity();
    double below = 0.0;
    for (std::size_t i = begin + 1; i < end; ++i) {
      below += weight(order[i - 1]);
      const float left = coordinate(order[i - 1], axis);
      const float right = coordinate(order[i], axis);
      if (!(left < right)) continue;
      const double miss = std::abs(below - target);
      if (miss < bestMiss) {
        bestMiss = miss;
        const float middle = static_cast<float>(0.5 * (static_cast<double>(left) + static_cast<double>(right)));
        best.plane = middle > left ? middle : right;  // keep left < plane <= right
        best.lowerCount = i - begin;
      }
    }
    return best;
  }

  Split chooseSplit(std::vector<std::uint32_t>& order, std::size_t begin, std::size_t end,
                    double fraction, const Bounds3f& box) const {
    double total = 0.0;
    for (std::size_t i = begin; i < end; ++i) total += weight(order[i]);
    for (int axis : axesByExtent(order, begin, end, box)) {
      const Split split = bestGap(order, begin, end, axis, fraction * total);
      if (split.lowerCount > 0) return split;  // bestGap left the range sorted along axis
    }
    // Fewer than two distinct points: cut the box in the middle of its longest side, so the
    // boxes still partition the domain (some blocks are then empty).
    const Vec3f extent = box.upper - box.lower;
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (extent[a] > extent[axis]) axis = a;
    Split split{axis, 0.5f * (box.lower[axis] + box.upper[axis]), 0};
    sortAlong(order, begin, end, axis);
    while (begin + split.lowerCount < end &&
           coordinate(order[begin + split.lowerCount], axis) < split.plane)
      ++split.lowerCount;
    return split;
  }

  std::span<const Vec3f> points_;
  std::span<const double> weights_;
  std::vector<KdNode>& nodes_;
  std::vector<Bounds3f>& boxes_;
  std::vector<int>& pointBlocks_;
};

void checkWeights(std::span<const Vec3f> points, std::span<const double> weights) {
  if (!weights.empty() && weights.size() != points.size())
    throw InternalError("KdDecomposition: " + std::to_string(weights.size()) + " weights for " +
                        std::to_string(points.size()) + " points");
  for (double w : weights)
    if (!std::isfinite(w) || w < 0.0)
      throw InternalError("KdDecomposition: weights must be finite and >= 0");
}

}  // namespace

KdDecomposition::KdDecomposition(std::span<const Vec3f> points, std::span<const double> weights,
                                 int blocks, const Bounds3f& domain) {
  if (blocks < 1) throw InternalError("KdDecomposition: blocks must be at least 1");
  if (points.size() > std::numeric_limits<std::uint32_t>::max())
    throw InternalError("KdDecomposition: too many points");
  checkWeights(points, weights);
  Bounds3f box = domain;
  if (box.empty()) {
    box = Bounds3f{};
    for (const Vec3f& p : points) box.extend(p);
    if (box.empty()) box = Bounds3f{Vec3f::Zero(), Vec3f::Zero()};
  }
  boxes_.resize(static_cast<std::size_t>(blocks));
  pointBlocks_.assign(points.size(), 0);
  std::vector<std::uint32_t> order(points.size());
  std::iota(order.begin(), order.end(), 0u);
  Builder(points, weights, nodes_, boxes_, pointBlocks_).build(order, 0, order.size(), blocks, 0, box);
  blockWeights_.assign(static_cast<std::size_t>(blocks), 0.0);
  for (std::size_t i = 0; i < points.size(); ++i)
    blockWeights_[static_cast<std::size_t>(pointBlocks_[i])] += weights.empty() ? 1.0 : weights[i];
}

std::vector<std::size_t> KdDecomposition::blockPointCounts() const {
  std::vector<std::size_t> counts(boxes_.size(), 0);
  for (int block : pointBlocks_) ++counts[static_cast<std::size_t>(block)];
  return counts;
}

int KdDecomposition::locate(const Vec3f& point) const {
  const KdNode* node = &nodes_.front();
  while (!node->isLeaf())
    node = &nodes_[static_cast<std::size_t>(point[node->axis] < node->split ? node->lower : node->upper)];
  return node->firstBlock;
}

namespace {

/// Appends the leaves under `node` front to back; lowerFirst(node) says which child is in front.
template <typename LowerFirst>
void traverse(const std::vector<KdNode>& nodes, int index, const LowerFirst& lowerFirst,
              std::vector<int>& order) {
  const KdNode& node = nodes[static_cast<std::size_t>(index)];
  if (node.isLeaf()) {
    order.push_back(node.firstBlock);
    return;
  }
  const bool lower = lowerFirst(node);
  traverse(nodes, lower ? node.lower : node.upper, lowerFirst, order);
  traverse(nodes, lower ? node.upper : node.lower, lowerFirst, order);
}

}  // namespace

std::vector<int> KdDecomposition::visibilityOrder(const Vec3f& eye) const {
  std::vector<int> order;
  order.reserve(boxes_.size());
  // A ray from the eye crosses each split plane at most once, so the eye's side is in front.
  traverse(nodes_, 0, [&](const KdNode& node) { return eye[node.axis] < node.split; }, order);
  return order;
}

std::vector<int> KdDecomposition::visibilityOrderOrthographic(const Vec3f& viewDirection) const {
  std::vector<int> order;
  order.reserve(boxes_.size());
  // Rays travelling towards +axis meet the lower side first.
  traverse(nodes_, 0, [&](const KdNode& node) { return viewDirection[node.axis] >= 0.0f; }, order);
  return order;
}

}  // namespace vrf::parallel
