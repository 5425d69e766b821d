#include "vrf/mesh/mesh_validation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <span>

#include "four_cell_corners.h"

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"

namespace vrf::mesh {
namespace {

/// Node index of the corner that differs from corner `c` in parametric axis `axis`.
constexpr int neighbourAlong(int c, int axis) {
  std::array<int, 3> p = kHexCorner[static_cast<std::size_t>(c)];
  p[static_cast<std::size_t>(axis)] ^= 1;
  for (int i = 0; i < 8; ++i)
    if (kHexCorner[static_cast<std::size_t>(i)] == p) return i;
  return -1;
}

/// neighbourAlong for every corner and axis, computed once at compile time: the Jacobian check
/// runs for every cell of every load, and the search per corner used to dominate it.
constexpr std::array<std::array<std::size_t, 3>, 8> kNeighbours = [] {
  std::array<std::array<std::size_t, 3>, 8> table{};
  for (int c = 0; c < 8; ++c)
    for (int axis = 0; axis < 3; ++axis)
      table[static_cast<std::size_t>(c)][static_cast<std::size_t>(axis)] =
          static_cast<std::size_t>(neighbourAlong(c, axis));
  return table;
}();

/// The 12 edges of a hex as (corner, neighbour) with corner < neighbour, from kNeighbours.
constexpr std::array<std::array<std::size_t, 2>, 12> kEdges = [] {
  std::array<std::array<std::size_t, 2>, 12> edges{};
  std::size_t count = 0;
  for (std::size_t c = 0; c < 8; ++c)
    for (std::size_t axis = 0; axis < 3; ++axis)
      if (c < kNeighbours[c][axis]) edges[count++] = {c, kNeighbours[c][axis]};
  return edges;
}();

constexpr std::size_t kGrain = 1u << 14;

#if defined(__x86_64__) && defined(__GNUC__)
#define VRF_JACOBIAN_AVX2 1

/// minScaledCornerJacobian of cells [first, first + 4), one per lane of a 4-double AVX2
/// vector (about a quarter of the scalar instructions). Each lane does the scalar form's
/// operations in its order: float-to-double conversions, no FMA (the target has none), the
/// determinant in Eigen's order, and std::max / std::min written as the same comparisons
/// (`a < b ? b : a`, `b < a ? b : a`), so every value has the same bits. Returns false, writing
/// nothing, where fourCellCorners cannot read the corners. Only this function is compiled for
/// AVX2; it is called where the CPU has it.
__attribute__((target("avx2"))) bool fourJacobiansAvx2(const float* points, std::size_t nodeCount,
                                                       const NodeId* cellNodes, std::size_t first, double* out) {
  const __m256d zero = _mm256_setzero_pd();
  {
    __m128 xf[8][3];
    if (!detail::fourCellCorners(points, nodeCount, cellNodes, first, xf)) return false;
    __m256d x[8][3];
#pragma GCC unroll 8
    for (std::size_t i = 0; i < 8; ++i)
#pragma GCC unroll 3
      for (std::size_t r = 0; r < 3; ++r) x[i][r] = _mm256_cvtps_pd(xf[i][r]);
    __m256d longest = zero;
#pragma GCC unroll 12
    for (const auto& [from, to] : kEdges) {
      const __m256d dx = x[to][0] - x[from][0];
      const __m256d dy = x[to][1] - x[from][1];
      const __m256d dz = x[to][2] - x[from][2];
      const __m256d squared = dx * dx + dy * dy + dz * dz;
      longest = longest < squared ? squared : longest;  // std::max(longest, squared)
    }
    longest = _mm256_sqrt_pd(longest);
    __m256d smallest = _mm256_set1_pd(std::numeric_limits<double>::infinity());
#pragma GCC unroll 8
    for (std::size_t c = 0; c < 8; ++c) {
      __m256d m[3][3];
#pragma GCC unroll 3
      for (std::size_t a = 0; a < 3; ++a) {
        const std::size_t other = kNeighbours[c][a];
#pragma GCC unroll 3
        for (std::size_t r = 0; r < 3; ++r) {
          const __m256d edge = x[other][r] - x[c][r];
          m[r][a] = kHexCorner[c][a] ? -1.0 * edge : 1.0 * edge;
        }
      }
      const __m256d det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                          m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                          m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
      smallest = det < smallest ? det : smallest;  // std::min(smallest, det)
    }
    const __m256d scaled = smallest / (longest * longest * longest);
    _mm256_storeu_pd(out, longest > zero ? scaled : zero);
  }
  return true;
}

bool jacobianAvx2Available() {
  static const bool available = __builtin_cpu_supports("avx2");
  return available;
}
#endif

}  // namespace

void minScaledCornerJacobians(const HexMesh& mesh, CellId first, std::span<double> out) {
  std::size_t done = 0;
#if defined(VRF_JACOBIAN_AVX2)
  static_assert(sizeof(Vec3f) == 3 * sizeof(float) && sizeof(Hex) == 8 * sizeof(NodeId),
                "the AVX2 form reads points as 3 floats and cells as 8 node ids");
  if (jacobianAvx2Available()) {
    const auto* points = reinterpret_cast<const float*>(mesh.points.data());
    const auto* cellNodes = reinterpret_cast<const NodeId*>(mesh.cells.data());
    for (; done + 4 <= out.size(); done += 4)
      if (!fourJacobiansAvx2(points, mesh.points.size(), cellNodes, first + done, out.data() + done))
        for (std::size_t i = done; i < done + 4; ++i) out[i] = minScaledCornerJacobian(mesh, static_cast<CellId>(first + i));
  }
#endif
  for (; done < out.size(); ++done) out[done] = minScaledCornerJacobian(mesh, static_cast<CellId>(first + done));
}

double minScaledCornerJacobian(const HexMesh& mesh, CellId cell) {
  // Scalar doubles with every operation spelled out (the Eigen form took some 1,200 instructions
  // per cell, as much as inflating the cell's share of a compressed file): the same operations in
  // the same order as Eigen's Vec3d::squaredNorm and Mat3d::determinant, so the same bits
  // (tests/mesh/corner_jacobian_test.cpp).
  const Hex& hex = mesh.cells[cell];
  // Unrolled whole, so that every table index is a constant and the corners live in registers.
  double x[8][3];
#pragma GCC unroll 8
  for (std::size_t i = 0; i < 8; ++i) {
    const Vec3f& p = mesh.points[hex[i]];
    for (std::size_t r = 0; r < 3; ++r) x[i][r] = static_cast<double>(p[static_cast<Eigen::Index>(r)]);
  }
  // The longest edge: each of the 12 edges once. The 24 corner edges are these, each twice and
  // once reversed, which leaves its squared length's bits alone; a NaN never wins std::max.
  double longest = 0.0;
#pragma GCC unroll 12
  for (const auto& [from, to] : kEdges) {
    const double dx = x[to][0] - x[from][0];
    const double dy = x[to][1] - x[from][1];
    const double dz = x[to][2] - x[from][2];
    longest = std::max(longest, dx * dx + dy * dy + dz * dz);
  }
  longest = std::sqrt(longest);
  if (!(longest > 0.0)) return 0.0;
  double smallest = std::numeric_limits<double>::infinity();
#pragma GCC unroll 8
  for (std::size_t c = 0; c < 8; ++c) {
    // m[r][a]: the edge along +xi_a at this corner (sign flipped where the corner sits at 1).
    double m[3][3];
#pragma GCC unroll 3
    for (std::size_t a = 0; a < 3; ++a) {
      const double sign = kHexCorner[c][a] ? -1.0 : 1.0;
      const std::size_t other = kNeighbours[c][a];
#pragma GCC unroll 3
      for (std::size_t r = 0; r < 3; ++r) m[r][a] = sign * (x[other][r] - x[c][r]);
    }
    // Eigen's 3x3 determinant: m00 (m11 m22 - m12 m21) - m01 (m10 m22 - m12 m20) + m02 (m10 m21 - m11 m20).
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    smallest = std::min(smallest, det);
  }
  return smallest / (longest * longest * longest);
}

bool ValidationReport::clean() const {
  return invertedCells == 0 && degenerateCells == 0 && nonFinitePoints == 0 && arrays.empty();
}

std::vector<std::string> ValidationReport::lines() const {
  std::vector<std::string> out;
  if (nonFinitePoints > 0)
    out.push_back(std::to_string(nonFinitePoints) + " node(s) with NaN/Inf coordinates (first: node " +
                  std::to_string(firstNonFinitePoint) + ")");
  if (invertedCells > 0)
    out.push_back(std::to_string(invertedCells) +
                  " inverted cell(s) (negative Jacobian at a corner; first: cell " +
                  std::to_string(firstInvertedCell) + ")");
  if (degenerateCells > 0)
    out.push_back(std::to_string(degenerateCells) +
                  " degenerate cell(s) (zero Jacobian at a corner; first: cell " +
                  std::to_string(firstDegenerateCell) + ")");
  for (const ArrayProblem& a : arrays)
    out.push_back(std::to_string(a.nonFiniteValues) + " NaN/Inf value(s) in " +
                  (a.pointArray ? "point" : "cell") + " array '" + a.name + "' (first: tuple " +
                  std::to_string(a.firstTuple) + ")");
  return out;
}

ValidationReport validateMesh(const HexMesh& mesh) {
  ValidationReport report;
  std::mutex merge;
  // Each chunk counts locally; merging keeps the smallest "first" index, so the result does not
  // depend on which thread ran which chunk.
  const auto keepFirst = [](std::uint64_t& count, std::uint64_t& first, std::uint64_t localCount,
                            std::uint64_t localFirst) {
    if (localCount == 0) return;
    first = count == 0 ? localFirst : std::min(first, localFirst);
    count += localCount;
  };

  parallelForChunks(mesh.points.size(), kGrain, [&](std::size_t begin, std::size_t end) {
    std::uint64_t count = 0, first = 0;
    for (std::size_t i = begin; i < end; ++i)
      if (!mesh.points[i].allFinite()) {
        if (count++ == 0) first = i;
      }
    std::lock_guard lock(merge);
    keepFirst(report.nonFinitePoints, report.firstNonFinitePoint, count, first);
  });

  const bool pointsFinite = report.nonFinitePoints == 0;
  if (pointsFinite) {
    parallelForChunks(mesh.cells.size(), kGrain, [&](std::size_t begin, std::size_t end) {
      std::uint64_t inverted = 0, firstInverted = 0, degenerate = 0, firstDegenerate = 0;
      std::array<double, 256> jacobians;
      for (std::size_t batch = begin; batch < end; batch += jacobians.size()) {
        const std::size_t count = std::min(jacobians.size(), end - batch);
        minScaledCornerJacobians(mesh, static_cast<CellId>(batch), std::span(jacobians.data(), count));
        for (std::size_t i = 0; i < count; ++i) {
          const double j = jacobians[i];
          const std::size_t c = batch + i;
          if (j < -kDegenerateJacobian) {
            if (inverted++ == 0) firstInverted = c;
          } else if (j <= kDegenerateJacobian) {
            if (degenerate++ == 0) firstDegenerate = c;
          }
        }
      }
      std::lock_guard lock(merge);
      keepFirst(report.invertedCells, report.firstInvertedCell, inverted, firstInverted);
      keepFirst(report.degenerateCells, report.firstDegenerateCell, degenerate, firstDegenerate);
    });
  }

  for (const FieldSet* set : {&mesh.pointData, &mesh.cellData}) {
    for (const DataArray& a : set->arrays()) {
      ArrayProblem problem{a.name, set == &mesh.pointData, 0, 0};
      const auto comps = static_cast<std::size_t>(std::max(a.components, 1));
      parallelForChunks(a.values.size(), kGrain * 4, [&](std::size_t begin, std::size_t end) {
        std::uint64_t count = 0, first = 0;
        for (std::size_t i = begin; i < end; ++i)
          if (!std::isfinite(a.values[i])) {
            if (count++ == 0) first = i / comps;
          }
        std::lock_guard lock(merge);
        keepFirst(problem.nonFiniteValues, problem.firstTuple, count, first);
      });
      if (problem.nonFiniteValues > 0) report.arrays.push_back(problem);
    }
  }
  return report;
}

std::vector<std::string> enforceValidation(const ValidationReport& report, ValidationPolicy policy,
                                           const std::string& source) {
  std::vector<std::string> lines = report.lines();
  if (lines.empty()) return lines;
  if (policy == ValidationPolicy::Error) {
    std::string what;
    for (const std::string& line : lines) what += (what.empty() ? "" : "; ") + line;
    throwInputError(source, "validation",
                    what + " (use --invalid=warn to load anyway)");
  }
  for (std::string& line : lines) line = source + ": warning: " + line;
  return lines;
}

}  // namespace vrf::mesh
