#include "vrf/field/gradient.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/core/parallel_first_touch.h"
#include "vrf/core/parallel.h"
#include "vrf/field/hex_shape.h"
#include "vrf/field/velocity_array.h"
#include "gradient_kernel.h"

namespace vrf::field {
namespace {

/// Resizes `values` to `count`, in huge pages when it is still empty (its first, largest fill).
template <typename T>
void resizeOnce(std::vector<T>& values, std::size_t count) {
  if (values.empty())
    resizeInHugePagesTouchedInParallel(values, count);
  else
    values.resize(count);
}

/// The corners of all cells, grouped by node: a corner is cell * 8 + k (node hex[k] of the cell),
/// so a node's corners sorted ascending are its cells in ascending order and, within a cell, its
/// positions k in ascending order (several for a degenerate cell that repeats the node). That
/// is the order of each node's sum, fixed by the mesh alone: the gradient is bitwise the same
/// for any thread count and any split into node ranges.
///
/// The table is built for one range of nodes at a time (a "slab") so that its size stays a
/// fraction of the connectivity: all slabs at once would add 4 bytes per corner (32 per cell)
/// to the pipeline's memory peak. A slab reads only the cells that touch its nodes' blocks
/// (NodeCounts), which on a mesh numbered in any spatial order is about its share of the cells.
template <typename CornerId>
class CornerSlab {
 public:
  /// Fills the table with the corners of nodes [first, first + degrees.size()), whose corner
  /// counts are `degrees`, from the cells [cellBegin, cellEnd), which hold all of them. Reuses
  /// the storage of an earlier fill (fresh pages cost more than writing them).
  void fill(const mesh::HexMesh& mesh, std::size_t first, std::span<const CornerId> degrees, std::size_t cellBegin,
            std::size_t cellEnd) {
    // The first fill allocates in huge pages (fresh pages are slow to fault in on a VM); later
    // fills reuse that storage.
    resizeOnce(ends_, degrees.size());
    CornerId total = 0;  // At most all corners, which CornerId counts.
    for (std::size_t i = 0; i < degrees.size(); ++i) {
      ends_[i] = total;  // The start of row i; the fill below advances it to the row's end.
      total += degrees[i];
    }
    resizeOnce(corners_, total);
    // One serial pass in cell order writes every row already sorted (no per-row sort) and needs
    // no atomics: a few instructions per corner, against some 180 for its gradient.
    const std::size_t count = degrees.size();
    for (std::size_t c = cellBegin; c < cellEnd; ++c) {
      const mesh::Hex& hex = mesh.cells[c];
      for (std::size_t k = 0; k < 8; ++k) {
        const std::size_t local = static_cast<std::size_t>(hex[k]) - first;  // Wraps for nodes below the slab.
        if (local < count) corners_[ends_[local]++] = static_cast<CornerId>(c * 8 + k);
      }
    }
  }

  /// The row ends and the corners, as gradient_kernel.h reads them.
  const CornerId* ends() const { return ends_.data(); }
  const CornerId* cornerData() const { return corners_.data(); }

  /// Corners of the slab's node i, ascending.
  std::span<const CornerId> corners(std::size_t i) const {
    const CornerId begin = i == 0 ? 0 : ends_[i - 1];
    return {corners_.data() + begin, static_cast<std::size_t>(ends_[i] - begin)};
  }

 private:
  std::vector<CornerId> ends_;  ///< End of each node's row (the start of the next).
  std::vector<CornerId> corners_;
};

/// Nodes per block of NodeCounts' cell ranges.
constexpr std::size_t kNodeBlock = 4096;

/// Corners per node (a node repeated in a cell counts once per position; CornerId counts all
/// corners, so no count can wrap), and for each block of kNodeBlock nodes the first and one past
/// the last cell that touches it.
template <typename CornerId>
struct NodeCounts {
  std::vector<CornerId> degrees;
  std::vector<std::size_t> blockFirstCell;
  std::vector<std::size_t> blockEndCell;

  explicit NodeCounts(const mesh::HexMesh& mesh)
      : blockFirstCell((mesh.nodeCount() + kNodeBlock - 1) / kNodeBlock, mesh.cellCount()),
        blockEndCell(blockFirstCell.size(), 0) {
    resizeInHugePagesTouchedInParallel(degrees, mesh.nodeCount());
    for (std::size_t c = 0; c < mesh.cellCount(); ++c)
      for (const mesh::NodeId n : mesh.cells[c]) {
        ++degrees[n];
        const std::size_t block = n / kNodeBlock;
        blockFirstCell[block] = std::min(blockFirstCell[block], c);
        blockEndCell[block] = c + 1;  // Cells come in ascending order.
      }
  }

  /// The cells that touch nodes [first, last), as [begin, end) (empty when none does).
  std::pair<std::size_t, std::size_t> cellRange(std::size_t first, std::size_t last) const {
    std::size_t begin = std::numeric_limits<std::size_t>::max(), end = 0;
    for (std::size_t block = first / kNodeBlock; block * kNodeBlock < last; ++block) {
      begin = std::min(begin, blockFirstCell[block]);
      end = std::max(end, blockEndCell[block]);
    }
    return {std::min(begin, end), end};
  }
};

/// Slabs hold at most this fraction of all corners (and at least kMinSlabCorners), so the table
/// adds about a sixteenth of 4 bytes per corner, twice (two slabs are alive at once), to the memory peak.
constexpr std::uint64_t kSlabsPerMesh = 16;
constexpr std::uint64_t kMinSlabCorners = std::uint64_t{1} << 22;

/// (-1)^(number of coordinates at 1) of corner k: the determinant sign of flipping the edges that
/// leave the corner towards -xi (hexCornerParametricGradient's signs), so that a valid cell has
/// det > 0 at every corner.
constexpr std::array<double, 8> kCornerParity{1.0, -1.0, 1.0, -1.0, -1.0, 1.0, -1.0, 1.0};

/// Two doubles in one register (the GCC/Clang vector extension: SSE2 on x86-64, NEON on arm64),
/// for two corners at once, and the lane mask of a comparison of two.
using Pair = double __attribute__((vector_size(16)));
using PairMask = std::int64_t __attribute__((vector_size(16)));

/// The three edges leaving corner `corner` of its cell (only they enter its gradient), relative to
/// the corner's node: e[a] = column a of dx, d[a] = column a of du, before the edge signs.
struct CornerEdges {
  double e[3][3];
  double d[3][3];
};

template <typename CornerId>
CornerEdges cornerEdges(const mesh::HexMesh& mesh, const float* velocity, CornerId corner, const double* xn,
                        const double* un) {
  const mesh::Hex& hex = mesh.cells[static_cast<std::size_t>(corner >> 3)];
  const auto k = static_cast<std::size_t>(corner & 7);
  CornerEdges edges;
  for (std::size_t a = 0; a < 3; ++a) {
    const mesh::NodeId other = hex[static_cast<std::size_t>(kHexEdgeNeighbour[k][a])];
    const Vec3f& po = mesh.points[other];
    const float* uo = velocity + 3 * static_cast<std::size_t>(other);
    for (std::size_t r = 0; r < 3; ++r) {
      edges.e[a][r] = double(po[static_cast<Eigen::Index>(r)]) - xn[r];
      edges.d[a][r] = double(uo[r]) - un[r];
    }
  }
  return edges;
}

/// J at one node: the determinant-weighted mean of its corner gradients. Returns false (J unset)
/// when no corner is valid (det > 0).
///
/// Weighted by det, a corner's term det * J = du (det dx^-1) = du adj(dx) needs no division, and
/// flipping an edge's direction flips the same column of dx and du, which leaves J alone and only
/// changes the sign of det: both signs are applied at once as the corner's parity (exactly: a
/// product with +-1 is not rounded). This equals physicalGradient's du adj / det weighted by det
/// up to rounding in double, far below the float the gradient is stored in.
///
/// Corners go two at a time, one per lane (0.6 times the instructions of one at a time): lane 0
/// sums the node's corners 0, 2, 4, ..., lane 1 corners 1, 3, 5, ... (in ascending corner order,
/// fixed by the mesh), and the lanes are added at the end. An invalid corner is masked out
/// bitwise, so NaN or infinite values of an inverted or degenerate corner do not reach the sum,
/// as if it were skipped.
template <typename CornerId>
bool nodeGradient(const mesh::HexMesh& mesh, const float* velocity, std::size_t n, std::span<const CornerId> corners,
                  std::array<double, 9>& j) {
  Pair sum[9] = {};
  Pair weight = {0.0, 0.0};
  const Pair zero = {0.0, 0.0};
  const Vec3f& pn = mesh.points[n];
  const double xn[3] = {pn.x(), pn.y(), pn.z()};
  const double un[3] = {velocity[3 * n], velocity[3 * n + 1], velocity[3 * n + 2]};
  for (std::size_t i = 0; i < corners.size(); i += 2) {
    const bool pair = i + 1 < corners.size();
    const CornerId first = corners[i];
    const CornerId second = pair ? corners[i + 1] : first;
    const CornerEdges p = cornerEdges(mesh, velocity, first, xn, un);
    const CornerEdges q = cornerEdges(mesh, velocity, second, xn, un);
    // A lone last corner is paired with itself at parity 0: det 0 (or NaN), masked out.
    const Pair parity = {kCornerParity[first & 7], pair ? kCornerParity[second & 7] : 0.0};
    Pair e[3][3];
    Pair d[3][3];
    for (std::size_t a = 0; a < 3; ++a)
      for (std::size_t r = 0; r < 3; ++r) {
        e[a][r] = Pair{p.e[a][r], q.e[a][r]};
        d[a][r] = Pair{p.d[a][r], q.d[a][r]};
      }
    // Rows of adj(dx): the cross products of the other two columns.
    const Pair c[3][3] = {{e[1][1] * e[2][2] - e[1][2] * e[2][1], e[1][2] * e[2][0] - e[1][0] * e[2][2],
                           e[1][0] * e[2][1] - e[1][1] * e[2][0]},
                          {e[2][1] * e[0][2] - e[2][2] * e[0][1], e[2][2] * e[0][0] - e[2][0] * e[0][2],
                           e[2][0] * e[0][1] - e[2][1] * e[0][0]},
                          {e[0][1] * e[1][2] - e[0][2] * e[1][1], e[0][2] * e[1][0] - e[0][0] * e[1][2],
                           e[0][0] * e[1][1] - e[0][1] * e[1][0]}};
    const Pair det = parity * (e[0][0] * c[0][0] + e[0][1] * c[0][1] + e[0][2] * c[0][2]);
    const PairMask valid = det > zero;  // All ones where the corner counts.
    for (std::size_t r = 0; r < 3; ++r)
      for (std::size_t col = 0; col < 3; ++col) {
        const Pair term = parity * (d[0][r] * c[0][col] + d[1][r] * c[1][col] + d[2][r] * c[2][col]);
        sum[r * 3 + col] += std::bit_cast<Pair>(std::bit_cast<PairMask>(term) & valid);
      }
    weight += std::bit_cast<Pair>(std::bit_cast<PairMask>(det) & valid);
  }
  const double total = weight[0] + weight[1];
  if (!(total > 0.0)) return false;
  for (std::size_t i = 0; i < 9; ++i) j[i] = (sum[i][0] + sum[i][1]) / total;
  return true;
}

template <typename CornerId>
std::uint64_t gradientBySlabs(const mesh::HexMesh& mesh, const mesh::DataArray& velocity, std::size_t grain,
                              std::uint64_t cornersPerSlab, bool avx2, float* gradient) {
  static_assert(sizeof(mesh::Hex) == 8 * sizeof(std::uint32_t) && sizeof(Vec3f) == 3 * sizeof(float),
                "the AVX2 kernel reads cells as 8 uint32 and points as 3 floats");
  [[maybe_unused]] const gradient_kernel::GradientInputs inputs{reinterpret_cast<const float*>(mesh.points.data()),
                                               velocity.values.data(),
                                               reinterpret_cast<const std::uint32_t*>(mesh.cells.data()),
                                               &kHexEdgeNeighbour, &kCornerParity};
  const NodeCounts<CornerId> counts(mesh);
  const std::vector<CornerId>& degrees = counts.degrees;
  const std::uint64_t totalCorners = std::uint64_t{8} * mesh.cellCount();
  const std::uint64_t slabCorners =
      cornersPerSlab > 0 ? cornersPerSlab : std::max(kMinSlabCorners, (totalCorners + kSlabsPerMesh - 1) / kSlabsPerMesh);
  // Whole nodes up to slabCorners (a node with more corners than that gets a slab alone).
  const auto slabEnd = [&](std::size_t first) {
    std::size_t last = first;
    std::uint64_t corners = 0;
    while (last < degrees.size() && (last == first || corners + degrees[last] <= slabCorners)) corners += degrees[last++];
    return last;
  };
  const auto fillSlab = [&](CornerSlab<CornerId>& slab, std::size_t first, std::size_t last) {
    const auto [cellBegin, cellEnd] = counts.cellRange(first, last);
    slab.fill(mesh, first, std::span(degrees).subspan(first, last - first), cellBegin, cellEnd);
  };
  CornerSlab<CornerId> slab;
  CornerSlab<CornerId> next;
  std::size_t first = 0;
  std::size_t last = slabEnd(first);
  fillSlab(slab, first, last);
  std::atomic<std::uint64_t> missing{0};
  while (first < degrees.size()) {
    // Task 0 fills the next slab (a serial pass over its cells) while the other tasks compute
    // this slab's nodes, chunk by fixed chunk; the two share nothing but the read-only mesh.
    const std::size_t nextLast = slabEnd(last);
    const std::size_t chunks = (last - first + grain - 1) / grain;
    parallelForChunks(1 + chunks, 1, [&](std::size_t task, std::size_t) {
      if (task == 0) {
        if (last < nextLast) fillSlab(next, last, nextLast);
        return;
      }
      const std::size_t begin = first + (task - 1) * grain;
      const std::size_t end = std::min(begin + grain, last);
      std::uint64_t without = 0;
#if defined(VRF_GRADIENT_KERNEL_AVX2)
      if (avx2) {
        without = gradient_kernel::nodeGradientsAvx2(inputs, slab.ends(), slab.cornerData(), first, begin, end, gradient);
        missing.fetch_add(without, std::memory_order_relaxed);
        return;
      }
#endif
      std::array<double, 9> j;
      for (std::size_t n = begin; n < end; ++n) {
        if (!nodeGradient(mesh, velocity.values.data(), n, slab.corners(n - first), j)) {
          ++without;  // J stays zero.
          continue;
        }
        float* out = gradient + n * 9;
        for (std::size_t i = 0; i < 9; ++i) out[i] = static_cast<float>(j[i]);
      }
      missing.fetch_add(without, std::memory_order_relaxed);  // A count: the same in any order.
    });
    std::swap(slab, next);
    first = last;
    last = nextLast;
  }
  return missing.load();
}

void checkNodalArray(const mesh::HexMesh& mesh, const mesh::DataArray& array, int components,
                     const std::string& source) {
  if (array.components != components)
    throwInputError(source, "point array '" + array.name + "'",
                    "has " + std::to_string(array.components) + " components, expected " +
                        std::to_string(components));
  if (array.values.size() != mesh.nodeCount() * static_cast<std::size_t>(components))
    throwInputError(source, "point array '" + array.name + "'",
                    "has " + std::to_string(array.tuples()) + " tuples for " +
                        std::to_string(mesh.nodeCount()) + " nodes");
}

}  // namespace

Mat3d cornerGradient(const std::array<Vec3d, 8>& x, const std::array<Vec3d, 8>& u, int corner, double& det) {
  return physicalGradient(hexCornerParametricGradient(u, corner), hexCornerParametricGradient(x, corner), det);
}

const mesh::DataArray& findVelocity(const mesh::HexMesh& mesh, const GradientOptions& options) {
  const VelocityArray chosen = resolveVelocityArray(mesh, options.velocityArray, options.source);
  const mesh::DataArray* velocity = mesh.pointData.find(chosen.name);
  if (chosen.association != Association::Point || velocity == nullptr)
    throwInputError(options.source, "velocity array",
                    "'" + chosen.name + "' is cell data; it must be converted to point data first");
  checkNodalArray(mesh, *velocity, 3, options.source);
  return *velocity;
}

bool gradientAvx2Available() {
#if defined(VRF_GRADIENT_KERNEL_AVX2)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

GradientResult computeNodalGradient(const mesh::HexMesh& mesh, const mesh::DataArray& velocity, std::size_t grain,
                                    std::uint64_t cornersPerSlab, GradientKernel kernel) {
  checkNodalArray(mesh, velocity, 3, "mesh");
  GradientResult result;
  result.gradient.name = std::string(kVelocityGradientName);
  result.gradient.components = 9;
  // Zero: a node without a valid corner keeps J = 0. In huge pages, first touched by every
  // thread: at 10^7 nodes this is the pipeline's largest fresh allocation, and the VM's page
  // faults cost seconds per GiB on one thread.
  resizeInHugePagesTouchedInParallel(result.gradient.values, mesh.nodeCount() * 9);
  if (kernel == GradientKernel::Auto) {
    const char* forced = std::getenv("VRF_GRADIENT_KERNEL");
    kernel = forced != nullptr && std::strcmp(forced, "portable") == 0 ? GradientKernel::Portable : GradientKernel::Avx2;
  }
  const bool avx2 = kernel == GradientKernel::Avx2 && gradientAvx2Available();
  // 32-bit corner ids (and row ends) while all corners can be counted in 32 bits (below 2^29
  // cells), else 64-bit.
  const bool narrow = mesh.cellCount() < (std::size_t{std::numeric_limits<std::uint32_t>::max()} + 1) / 8;
  result.nodesWithoutValidCorner =
      narrow ? gradientBySlabs<std::uint32_t>(mesh, velocity, grain, cornersPerSlab, avx2, result.gradient.values.data())
             : gradientBySlabs<std::uint64_t>(mesh, velocity, grain, cornersPerSlab, avx2, result.gradient.values.data());
  return result;
}

GradientResult computeVelocityGradient(const mesh::HexMesh& mesh, const GradientOptions& options) {
  if (!options.gradientArray.empty()) {
    const mesh::DataArray* given = mesh.pointData.find(options.gradientArray);
    if (!given) throwInputError(options.source, "point data", "no gradient array named '" + options.gradientArray + "'");
    checkNodalArray(mesh, *given, 9, options.source);
    GradientResult result;
    result.gradient = *given;
    result.gradient.name = std::string(kVelocityGradientName);
    return result;
  }
  return computeNodalGradient(mesh, findVelocity(mesh, options), options.grain);
}

}  // namespace vrf::field
