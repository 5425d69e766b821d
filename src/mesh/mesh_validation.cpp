#include "vrf/mesh/mesh_validation.h"

#include <algorithm>
#include <cmath>
#include <mutex>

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

constexpr std::size_t kGrain = 1u << 14;

}  // namespace

double minScaledCornerJacobian(const HexMesh& mesh, CellId cell) {
  const Hex& hex = mesh.cells[cell];
  std::array<Vec3d, 8> x;
  for (std::size_t i = 0; i < 8; ++i) x[i] = mesh.points[hex[i]].cast<double>();
  double longest = 0.0;
  for (int c = 0; c < 8; ++c)
    for (int axis = 0; axis < 3; ++axis)
      longest = std::max(longest, (x[kNeighbours[static_cast<std::size_t>(c)][static_cast<std::size_t>(axis)]] -
                                   x[static_cast<std::size_t>(c)]).squaredNorm());
  longest = std::sqrt(longest);
  if (!(longest > 0.0)) return 0.0;
  double smallest = std::numeric_limits<double>::infinity();
  for (int c = 0; c < 8; ++c) {
    // Edge vectors along +xi, +eta, +zeta at this corner (flip the sign where the corner sits at 1).
    Mat3d jac;
    for (int axis = 0; axis < 3; ++axis) {
      const double sign = kHexCorner[static_cast<std::size_t>(c)][static_cast<std::size_t>(axis)] ? -1.0 : 1.0;
      jac.col(axis) = sign * (x[kNeighbours[static_cast<std::size_t>(c)][static_cast<std::size_t>(axis)]] -
                              x[static_cast<std::size_t>(c)]);
    }
    smallest = std::min(smallest, jac.determinant());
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
      for (std::size_t c = begin; c < end; ++c) {
        const double j = minScaledCornerJacobian(mesh, static_cast<CellId>(c));
        if (j < -kDegenerateJacobian) {
          if (inverted++ == 0) firstInverted = c;
        } else if (j <= kDegenerateJacobian) {
          if (degenerate++ == 0) firstDegenerate = c;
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
