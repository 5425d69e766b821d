#pragma once
/// \file Data-parallel loading for distributed rendering: every rank reads or generates a disjoint
/// share of the cells, the ranks agree on a k-d decomposition of the cell centroids (one block per
/// rank), and each cell is sent to every rank whose block, grown by a margin, it overlaps.
///
/// What a rank then holds, for its block B:
/// - core cells: those overlapping B grown by the sampling margin (>= one step). Every point of
///   the ray within a step of B lies in a core cell, so the rank sees the mesh's true coverage
///   there and gives each of its samples the same segment as one process does;
/// - ghost cells: those overlapping B grown by the sampling margin plus the largest cell diagonal,
///   which include every cell sharing a node with a core cell, so the corner-weighted nodal
///   gradient at every node of a core cell equals the one-process gradient ("trusted" nodes).
/// Shared nodes are merged by global node id (generators, single files: the node index; .pvtu:
/// GlobalNodeIds when every piece has them) or else by exact coordinates, as io::mergePieces does.
///
/// Input strategies: a generator creates only the cells of each rank's share (cell index range);
/// a .pvtu is read piece by piece, rank r reading pieces r, r + P, ... (memory per rank ~1/P); a
/// single .vtk/.vtu file is read whole by every rank (the formats have no random access to cells),
/// which then keeps an index range; the peak memory of that read is the whole mesh on every rank.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "vrf/core/types.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/mesh/mesh_validation.h"
#include "vrf/parallel/communicator.h"
#include "vrf/parallel/kd_decomposition.h"
#include "vrf/render/scene.h"

namespace vrf::render {

struct DomainLoadOptions {
  std::filesystem::path sceneDirectory = ".";  ///< Relative input paths resolve against this.
  mesh::ValidationPolicy validation = mesh::ValidationPolicy::Error;
  double step = 0.0;                           ///< sampling.step of the scene; 0 = the mesh default.
};

/// One rank's share of the mesh.
struct LocalDomain {
  mesh::HexMesh mesh;                        ///< Core and ghost cells, nodes merged.
  std::vector<std::uint8_t> trustedNodes;    ///< 1 for nodes of core cells (exact gradients).
  std::vector<std::uint8_t> ownedCells;      ///< 1 for cells whose centroid the decomposition puts in B.
  std::unique_ptr<parallel::KdDecomposition> decomposition;  ///< The same on every rank; block = rank.
  Bounds3f bounds;                           ///< Bounds of the whole mesh.
  double defaultStep = 1.0;                  ///< CellStatistics::defaultStep() of the whole mesh.
  std::uint64_t globalCells = 0;
  std::string source;                        ///< Names the input in messages.
  std::uint64_t bytesSent = 0;               ///< Sent by this rank while distributing cells.
  std::vector<std::string> warnings;         ///< Validation warnings of what this rank read.
};

/// Collective over `communicator`: loads this rank's share of `input`. A local failure (an
/// unreadable piece) is reported once by the lowest failing rank (parallel::agreeOnFailure).
LocalDomain loadDomain(const InputDesc& input, const DomainLoadOptions& options, parallel::Communicator& communicator);

}  // namespace vrf::render
