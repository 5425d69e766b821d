#include "vrf/mesh/higher_order_hex.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <tuple>
#include <utility>

#include "vrf/core/error.h"
#include "vrf/mesh/vtk_cell_type.h"

namespace vrf::mesh {
namespace {

constexpr int kQuadraticHex = 25;
constexpr int kTriquadraticHex = 29;
constexpr int kLagrangeHex = 72;

/// Node count of a lattice of orders `order`.
std::size_t latticeSize(const std::array<int, 3>& order) {
  return static_cast<std::size_t>(order[0] + 1) * static_cast<std::size_t>(order[1] + 1) *
         static_cast<std::size_t>(order[2] + 1);
}

/// Position of lattice node (i, j, k) in a lattice array, i fastest.
std::size_t latticeIndex(int i, int j, int k, const std::array<int, 3>& order) {
  return static_cast<std::size_t>(i) +
         static_cast<std::size_t>(order[0] + 1) *
             (static_cast<std::size_t>(j) + static_cast<std::size_t>(order[1] + 1) * static_cast<std::size_t>(k));
}

/// A float as the file would show it ("3", "2.5", "1e+30").
std::string formatValue(float value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", static_cast<double>(value));
  return text;
}

/// The orders of cell `cell`, or an InputError naming what is wrong with it.
std::array<int, 3> cellOrder(const HigherOrderCell& cell, const DataArray* degrees, const std::string& source) {
  const std::string place = "cell " + std::to_string(cell.fileIndex);
  const std::string type = vtkCellTypeName(cell.vtkType);
  if (cell.vtkType == kQuadraticHex || cell.vtkType == kTriquadraticHex) {
    const std::size_t expected = cell.vtkType == kQuadraticHex ? 20 : 27;
    if (cell.nodeCount != expected)
      throwInputError(source, place, type + " needs " + std::to_string(expected) + " nodes, got " +
                                         std::to_string(cell.nodeCount));
    return {2, 2, 2};
  }
  if (degrees) {
    std::array<int, 3> order{};
    for (int axis = 0; axis < 3; ++axis) {
      const float value = degrees->at(static_cast<std::size_t>(cell.fileIndex), axis);
      // An order beyond the node count is impossible; capping it also keeps it an exact int.
      const auto largest = static_cast<float>(std::min<std::size_t>(cell.nodeCount, std::size_t{1} << 24));
      if (!(value >= 1.0f) || value > largest || value != std::floor(value))
        throwInputError(source, place,
                        type + " order " + formatValue(value) + " (axis " + std::to_string(axis) + " of cell array '" +
                            degrees->name + "') is not an integer of at least 1 that its " +
                            std::to_string(cell.nodeCount) + " nodes allow");
      order[static_cast<std::size_t>(axis)] = static_cast<int>(value);
    }
    // Each order is at most 2^24: the first product fits 64 bits, the second when checked.
    const std::uint64_t plane = static_cast<std::uint64_t>(order[0] + 1) * static_cast<std::uint64_t>(order[1] + 1);
    const auto last = static_cast<std::uint64_t>(order[2] + 1);
    const bool fits = plane <= std::numeric_limits<std::uint64_t>::max() / last;
    if (!fits || plane * last != cell.nodeCount)
      throwInputError(source, place,
                      type + " of orders " + std::to_string(order[0]) + " x " + std::to_string(order[1]) + " x " +
                          std::to_string(order[2]) + " needs " +
                          (fits ? std::to_string(plane * last) : std::string("more than 2^64")) + " nodes, got " +
                          std::to_string(cell.nodeCount));
    return order;
  }
  // Uniform order p from (p+1)^3 nodes.
  auto side = static_cast<std::size_t>(std::llround(std::cbrt(static_cast<double>(cell.nodeCount))));
  if (side < 2 || side * side * side != cell.nodeCount)
    throwInputError(source, place,
                    type + " with " + std::to_string(cell.nodeCount) +
                        " nodes and no HigherOrderDegrees cell array: (p+1)^3 nodes are needed for an order p >= 1");
  const int p = static_cast<int>(side) - 1;
  return {p, p, p};
}

/// Ordering of nodes whose weighted sum makes a new node: the same in every piece of a .pvtu,
/// so the same face gives bitwise the same centre wherever it is computed.
struct NodeOrder {
  const HexMesh& mesh;
  bool operator()(NodeId a, NodeId b) const {
    if (!mesh.globalNodeIds.empty()) return mesh.globalNodeIds[a] < mesh.globalNodeIds[b];
    const Vec3f& pa = mesh.points[a];
    const Vec3f& pb = mesh.points[b];
    return std::tie(pa.x(), pa.y(), pa.z(), a) < std::tie(pb.x(), pb.y(), pb.z(), b);
  }
};

/// splitmix64's finaliser: spreads corner ids over 64 bits.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

/// A negative global id for a node made from `corners` (global ids); `salt` tells face centres
/// from body centres. File ids are non-negative, so new ids never meet them; two different
/// faces meet only with the 2^-63 chance of a hash collision.
std::int64_t syntheticGlobalId(std::vector<std::int64_t> corners, std::uint64_t salt) {
  std::sort(corners.begin(), corners.end());
  std::uint64_t h = mix(salt);
  for (const std::int64_t id : corners) h = mix(h ^ static_cast<std::uint64_t>(id));
  return -1 - static_cast<std::int64_t>(h >> 1);
}

/// Builds the new nodes of quadratic cells: the point, its point values and its global id.
class NodeMaker {
 public:
  explicit NodeMaker(HexMesh& mesh) : mesh_(mesh) {}

  /// A new node Σ weight·node over `terms` (sorted here into NodeOrder first).
  NodeId make(std::vector<std::pair<NodeId, double>> terms, std::int64_t globalId) {
    std::sort(terms.begin(), terms.end(),
              [&](const auto& a, const auto& b) { return NodeOrder{mesh_}(a.first, b.first); });
    Vec3d point = Vec3d::Zero();
    for (const auto& [node, weight] : terms) point += weight * mesh_.points[node].cast<double>();
    const auto id = static_cast<NodeId>(mesh_.points.size());
    mesh_.points.push_back(point.cast<float>());
    for (DataArray& array : mesh_.pointData.arrays())
      for (int c = 0; c < array.components; ++c) {
        double value = 0;
        for (const auto& [node, weight] : terms) value += weight * static_cast<double>(array.at(node, c));
        array.values.push_back(static_cast<float>(value));
      }
    if (!mesh_.globalNodeIds.empty()) mesh_.globalNodeIds.push_back(globalId);
    return id;
  }

  const HexMesh& mesh() const { return mesh_; }

 private:
  HexMesh& mesh_;
};

/// Fills the missing face centres and body centre of a quadratic cell's order-2 lattice
/// (entries equal to kMissing): the serendipity interpolation of the cell at those points.
constexpr NodeId kMissing = static_cast<NodeId>(-1);

void completeQuadraticLattice(std::vector<NodeId>& lattice, NodeMaker& maker,
                              std::map<std::array<NodeId, 4>, NodeId>& faceCentres) {
  constexpr std::array<int, 3> kOrder{2, 2, 2};
  const auto at = [&](int i, int j, int k) { return lattice[latticeIndex(i, j, k, kOrder)]; };
  const bool ids = !maker.mesh().globalNodeIds.empty();
  const auto globalIds = [&](const auto& nodes) {
    std::vector<std::int64_t> result;
    if (ids)
      for (const NodeId n : nodes) result.push_back(maker.mesh().globalNodeIds[n]);
    return result;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side <= 2; side += 2) {
      // Lattice point (u, v) of the face: axis `axis` fixed at `side`, the other two from u, v.
      const auto facePoint = [&](int u, int v) {
        std::array<int, 3> ijk{};
        ijk[static_cast<std::size_t>(axis)] = side;
        ijk[static_cast<std::size_t>((axis + 1) % 3)] = u;
        ijk[static_cast<std::size_t>((axis + 2) % 3)] = v;
        return ijk;
      };
      std::array<NodeId, 4> corners{};
      std::vector<std::pair<NodeId, double>> terms;
      int c = 0;
      for (int v = 0; v <= 2; ++v)
        for (int u = 0; u <= 2; ++u) {
          if (u == 1 && v == 1) continue;
          const auto ijk = facePoint(u, v);
          const NodeId node = at(ijk[0], ijk[1], ijk[2]);
          const bool corner = u != 1 && v != 1;
          if (corner) corners[static_cast<std::size_t>(c++)] = node;
          terms.emplace_back(node, corner ? -0.25 : 0.5);
        }
      const auto centre = facePoint(1, 1);
      std::array<NodeId, 4> key = corners;
      std::sort(key.begin(), key.end());
      const auto found = faceCentres.find(key);
      const NodeId node = found != faceCentres.end()
                              ? found->second
                              : faceCentres.emplace(key, maker.make(std::move(terms), ids ? syntheticGlobalId(globalIds(corners), 4) : 0))
                                    .first->second;
      lattice[latticeIndex(centre[0], centre[1], centre[2], kOrder)] = node;
    }
  std::vector<std::pair<NodeId, double>> terms;
  std::vector<NodeId> corners;
  for (int k = 0; k <= 2; ++k)
    for (int j = 0; j <= 2; ++j)
      for (int i = 0; i <= 2; ++i) {
        const int middles = (i == 1) + (j == 1) + (k == 1);
        if (middles == 0) {
          corners.push_back(at(i, j, k));
          terms.emplace_back(at(i, j, k), -0.25);
        } else if (middles == 1) {
          terms.emplace_back(at(i, j, k), 0.25);
        }
      }
  lattice[latticeIndex(1, 1, 1, kOrder)] =
      maker.make(std::move(terms), ids ? syntheticGlobalId(globalIds(corners), 8) : 0);
}

}  // namespace

bool isHigherOrderHex(int vtkType) {
  return vtkType == kQuadraticHex || vtkType == kTriquadraticHex || vtkType == kLagrangeHex;
}

std::size_t lagrangeHexPointIndex(int i, int j, int k, const std::array<int, 3>& order) {
  const int p = order[0], q = order[1], r = order[2];
  const bool iEnd = i == 0 || i == p, jEnd = j == 0 || j == q, kEnd = k == 0 || k == r;
  // Nodes strictly inside an edge along each axis.
  const std::size_t ni = static_cast<std::size_t>(p - 1), nj = static_cast<std::size_t>(q - 1),
                    nk = static_cast<std::size_t>(r - 1);
  const auto di = static_cast<std::size_t>(i - 1), dj = static_cast<std::size_t>(j - 1),
             dk = static_cast<std::size_t>(k - 1);
  // The corner of the bottom quad (0-1-2-3 counter-clockwise) above or below which (i, j) lies.
  const auto quadCorner = [&] { return static_cast<std::size_t>(i ? (j ? 2 : 1) : (j ? 3 : 0)); };
  const int ends = iEnd + jEnd + kEnd;
  if (ends == 3) return quadCorner() + (k ? 4 : 0);
  std::size_t offset = 8;
  if (ends == 2) {
    // Edges 0-3 run around the bottom (0-1, 1-2, 3-2, 0-3, each towards increasing i or j),
    // 4-7 the same around the top, 8-11 upwards from corners 0, 1, 2, 3.
    const std::size_t ring = k ? 2 * (ni + nj) : 0;
    if (!iEnd) return offset + di + (j ? ni + nj : 0) + ring;
    if (!jEnd) return offset + dj + (i ? ni : 2 * ni + nj) + ring;
    return offset + 4 * (ni + nj) + dk + nk * quadCorner();
  }
  offset += 4 * (ni + nj + nk);
  if (ends == 1) {
    // Faces i = 0, i = p, j = 0, j = q, k = 0, k = r; each row-major in its two free axes.
    if (iEnd) return offset + dj + nj * dk + (i ? nj * nk : 0);
    offset += 2 * nj * nk;
    if (jEnd) return offset + di + ni * dk + (j ? ni * nk : 0);
    offset += 2 * ni * nk;
    return offset + di + ni * dj + (k ? ni * nj : 0);
  }
  offset += 2 * (nj * nk + ni * nk + ni * nj);
  return offset + di + ni * (dj + nj * dk);
}

void subdivideHigherOrderHexes(HexMesh& mesh, const HigherOrderCells& cells, std::uint64_t fileCells,
                               const std::string& source) {
  if (cells.empty()) return;
  const DataArray* degrees = cells.degreesArray.empty() ? nullptr : mesh.cellData.find(cells.degreesArray);
  if (degrees && (degrees->components != 3 || degrees->tuples() != fileCells))
    throwInputError(source, "cell array '" + degrees->name + "'",
                    "has " + std::to_string(degrees->components) + " components and " +
                        std::to_string(degrees->tuples()) + " tuples; the orders of higher-order cells need 3 x " +
                        std::to_string(fileCells));

  // Orders first: the output sizes are known, and checked, before anything grows.
  std::vector<std::array<int, 3>> orders(cells.cells.size());
  std::uint64_t outCells = mesh.cells.size();
  std::uint64_t newNodes = 0;
  for (std::size_t c = 0; c < cells.cells.size(); ++c) {
    const HigherOrderCell& cell = cells.cells[c];
    orders[c] = cellOrder(cell, cell.vtkType == kLagrangeHex ? degrees : nullptr, source);
    outCells += static_cast<std::uint64_t>(orders[c][0]) * static_cast<std::uint64_t>(orders[c][1]) *
                static_cast<std::uint64_t>(orders[c][2]);
    if (cell.vtkType == kQuadraticHex) newNodes += 7;
  }
  if (outCells > kMaxCells)
    throwInputError(source, "cells",
                    "subdividing the higher-order cells gives " + std::to_string(outCells) +
                        " cells, past the 32-bit limit of " + std::to_string(kMaxCells) +
                        "; split the mesh into pieces (.pvtu)");
  if (mesh.points.size() + newNodes > kMaxNodes)
    throwInputError(source, "points",
                    "subdividing the quadratic cells may add " + std::to_string(newNodes) + " nodes to " +
                        std::to_string(mesh.points.size()) + ", past the 32-bit limit of " +
                        std::to_string(kMaxNodes) + "; split the mesh into pieces (.pvtu)");

  std::vector<Hex> linear = std::move(mesh.cells);
  mesh.cells.clear();
  mesh.cells.reserve(static_cast<std::size_t>(outCells));
  std::vector<std::uint64_t> parent;  // file cell of each output cell
  parent.reserve(static_cast<std::size_t>(outCells));
  std::size_t nextLinear = 0;
  const auto copyLinearUpTo = [&](std::uint64_t end, std::uint64_t higherOrderBefore) {
    for (; nextLinear < end; ++nextLinear) {
      mesh.cells.push_back(linear[nextLinear]);
      parent.push_back(nextLinear + higherOrderBefore);
    }
  };
  NodeMaker maker(mesh);
  std::map<std::array<NodeId, 4>, NodeId> faceCentres;
  std::vector<NodeId> lattice;
  for (std::size_t c = 0; c < cells.cells.size(); ++c) {
    const HigherOrderCell& cell = cells.cells[c];
    if (cell.linearCellsBefore < nextLinear || cell.linearCellsBefore > linear.size())
      throw InternalError("subdivideHigherOrderHexes: cells out of file order");
    copyLinearUpTo(cell.linearCellsBefore, c);
    const std::array<int, 3>& order = orders[c];
    lattice.assign(latticeSize(order), kMissing);
    for (int k = 0; k <= order[2]; ++k)
      for (int j = 0; j <= order[1]; ++j)
        for (int i = 0; i <= order[0]; ++i) {
          const std::size_t vtk = lagrangeHexPointIndex(i, j, k, order);
          if (vtk < cell.nodeCount) lattice[latticeIndex(i, j, k, order)] = cells.nodes[cell.firstNode + vtk];
        }
    if (cell.vtkType == kQuadraticHex) {
      completeQuadraticLattice(lattice, maker, faceCentres);
      ++mesh.subdivided.quadratic;
    } else if (cell.vtkType == kTriquadraticHex) {
      ++mesh.subdivided.triquadratic;
    } else {
      ++mesh.subdivided.lagrange;
    }
    for (int k = 0; k < order[2]; ++k)
      for (int j = 0; j < order[1]; ++j)
        for (int i = 0; i < order[0]; ++i) {
          Hex child{};
          for (std::size_t n = 0; n < 8; ++n)
            child[n] = lattice[latticeIndex(i + kHexCorner[n][0], j + kHexCorner[n][1], k + kHexCorner[n][2], order)];
          mesh.cells.push_back(child);
          parent.push_back(cell.fileIndex);
          ++mesh.subdivided.childCells;
        }
  }
  copyLinearUpTo(linear.size(), cells.cells.size());

  if (degrees) mesh.cellData.remove(cells.degreesArray);
  for (DataArray& array : mesh.cellData.arrays()) {
    if (array.tuples() != fileCells || array.components <= 0) continue;  // MeshBuilder::finish reports it
    const auto components = static_cast<std::size_t>(array.components);
    std::vector<float> values(parent.size() * components);
    for (std::size_t out = 0; out < parent.size(); ++out)
      std::copy_n(array.values.begin() + static_cast<std::ptrdiff_t>(parent[out] * components), components,
                  values.begin() + static_cast<std::ptrdiff_t>(out * components));
    array.values = std::move(values);
  }
}

}  // namespace vrf::mesh
