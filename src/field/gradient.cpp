#include "vrf/field/gradient.h"

#include <algorithm>

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/field/hex_shape.h"
#include "vrf/field/velocity_array.h"

namespace vrf::field {
namespace {

/// Node-to-cell incidence in compressed rows: cells of node n are cells[offsets[n] .. offsets[n+1]),
/// ascending, each listed once even if the node appears twice in a (degenerate) cell.
struct NodeCells {
  std::vector<std::uint64_t> offsets;
  std::vector<mesh::CellId> cells;
};

NodeCells buildNodeCells(const mesh::HexMesh& mesh) {
  NodeCells nc;
  const std::size_t nodes = mesh.nodeCount();
  nc.offsets.assign(nodes + 1, 0);
  // Counting is memory bound and cheap next to the gradient itself; a serial pass keeps the
  // table (and so the summation order) independent of threads.
  const auto forEachIncidence = [&](auto&& visit) {
    for (std::size_t c = 0; c < mesh.cellCount(); ++c) {
      const mesh::Hex& hex = mesh.cells[c];
      for (std::size_t k = 0; k < 8; ++k) {
        const bool repeated = std::find(hex.begin(), hex.begin() + static_cast<std::ptrdiff_t>(k), hex[k]) !=
                              hex.begin() + static_cast<std::ptrdiff_t>(k);
        if (!repeated) visit(hex[k], static_cast<mesh::CellId>(c));
      }
    }
  };
  forEachIncidence([&](mesh::NodeId n, mesh::CellId) { ++nc.offsets[n + 1]; });
  for (std::size_t n = 0; n < nodes; ++n) nc.offsets[n + 1] += nc.offsets[n];
  nc.cells.resize(nc.offsets[nodes]);
  std::vector<std::uint64_t> cursor(nc.offsets.begin(), nc.offsets.end() - 1);
  forEachIncidence([&](mesh::NodeId n, mesh::CellId c) { nc.cells[cursor[n]++] = c; });
  return nc;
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

GradientResult computeNodalGradient(const mesh::HexMesh& mesh, const mesh::DataArray& velocity, std::size_t grain) {
  checkNodalArray(mesh, velocity, 3, "mesh");
  const NodeCells nc = buildNodeCells(mesh);
  GradientResult result;
  result.gradient.name = std::string(kVelocityGradientName);
  result.gradient.components = 9;
  result.gradient.values.assign(mesh.nodeCount() * 9, 0.0f);
  std::vector<std::uint8_t> missing(mesh.nodeCount(), 0);

  parallelForChunks(mesh.nodeCount(), grain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t n = begin; n < end; ++n) {
      Mat3d sum = Mat3d::Zero();
      double weight = 0.0;
      const Vec3d xn = mesh.points[n].cast<double>();
      const Vec3d un = vectorAt(velocity, n);
      for (std::uint64_t e = nc.offsets[n]; e < nc.offsets[n + 1]; ++e) {
        const mesh::Hex& hex = mesh.cells[nc.cells[e]];
        for (std::size_t k = 0; k < 8; ++k) {
          if (hex[k] != n) continue;
          // Only the three edges leaving this corner enter its gradient (hexCornerParametricGradient).
          Mat3d dx;
          Mat3d du;
          for (std::size_t a = 0; a < 3; ++a) {
            const mesh::NodeId other = hex[static_cast<std::size_t>(kHexEdgeNeighbour[k][a])];
            const double sign = mesh::kHexCorner[k][a] ? -1.0 : 1.0;
            dx.col(static_cast<Eigen::Index>(a)) = sign * (mesh.points[other].cast<double>() - xn);
            du.col(static_cast<Eigen::Index>(a)) = sign * (vectorAt(velocity, other) - un);
          }
          double det = 0.0;
          const Mat3d j = physicalGradient(du, dx, det);
          if (!(det > 0.0)) continue;
          sum += det * j;
          weight += det;
        }
      }
      float* out = result.gradient.values.data() + n * 9;
      if (!(weight > 0.0)) {
        missing[n] = 1;
        continue;
      }
      const Mat3d j = sum / weight;
      for (Eigen::Index r = 0; r < 3; ++r)
        for (Eigen::Index c = 0; c < 3; ++c) out[r * 3 + c] = static_cast<float>(j(r, c));
    }
  });
  result.nodesWithoutValidCorner =
      static_cast<std::uint64_t>(std::count(missing.begin(), missing.end(), std::uint8_t{1}));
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
