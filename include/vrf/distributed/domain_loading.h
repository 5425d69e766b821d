#pragma once
/// \file Data-parallel loading: every rank reads or generates a disjoint share of the cells
/// (share_reading.h), the ranks agree on a k-d decomposition of the cell centroids (one block per
/// rank), and each cell is sent to every rank whose block, grown by the ghost margin, it overlaps
/// (cell_exchange.h). Shared nodes are merged by global node id when every share has them, else
/// by exact coordinates (mesh::mergeSharedNodes).
///
/// What a rank then holds, for its block B: the cells overlapping B grown by the ghost margin;
/// among them the core cells, overlapping B grown by the core margin, whose nodes are "trusted".
/// The margins are the caller's rule (a renderer needs the sampling step and the cell size, see
/// render/render_margins.h); they depend on whole-mesh facts that are known only once the shares
/// are read, so the rule is asked for them in the middle of the load.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vrf/core/types.h"
#include "vrf/distributed/load_steps.h"
#include "vrf/distributed/share_reading.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/parallel/communicator.h"
#include "vrf/parallel/kd_decomposition.h"

namespace vrf::distributed {

/// Facts about the whole mesh, reduced over the ranks' shares (the same on every rank).
struct WholeMeshFacts {
  Bounds3f bounds;
  double defaultStep = 1.0;      ///< mesh::CellStatistics::defaultStep() of the whole mesh.
  double maxCellDiagonal = 0.0;  ///< The largest cell diagonal.
  std::uint64_t cells = 0;
  /// The point and cell arrays every share holds: names, components and source types only (no
  /// values), so that the rule can decide which cell arrays a rank needs.
  mesh::FieldSet pointArrays, cellArrays;
};

/// How far beyond its block a rank needs cells (the ghost margin is the larger).
struct DomainMargins {
  double core = 0.0;   ///< Cells overlapping the block grown by this are core; their nodes trusted.
  double ghost = 0.0;  ///< Cells overlapping the block grown by this are sent to the rank.
  /// Cell arrays that travel with the cells (point arrays always do); the others are dropped.
  std::vector<std::string> cellArrays;
};

using MarginRule = std::function<DomainMargins(const WholeMeshFacts&)>;

/// One rank's share of the mesh.
struct LocalDomain {
  mesh::HexMesh mesh;                        ///< Core and ghost cells, nodes merged; the rule's cell arrays.
  std::vector<std::uint8_t> trustedNodes;    ///< 1 for nodes of core cells.
  std::vector<std::uint8_t> ownedCells;      ///< 1 for cells whose centroid the decomposition puts in B.
  std::unique_ptr<parallel::KdDecomposition> decomposition;  ///< The same on every rank; block = rank.
  Bounds3f bounds;                           ///< Bounds of the whole mesh.
  double defaultStep = 1.0;                  ///< CellStatistics::defaultStep() of the whole mesh.
  std::uint64_t globalCells = 0;
  std::string source;                        ///< Names the input in messages.
  std::uint64_t bytesSent = 0;               ///< Sent by this rank while distributing cells.
  LoadSteps steps;                           ///< This rank's time in each step of the load.
  std::vector<std::string> warnings;         ///< Validation warnings of what this rank read.
};

/// Collective over `communicator`: loads this rank's share of `input`, with the margins
/// margins(facts) (called once per rank, with the same facts everywhere). A local failure (an
/// unreadable piece) is reported once by the lowest failing rank (parallel::agreeOnFailure); a
/// mesh without cells, or pieces that disagree on the point arrays, are InputErrors.
LocalDomain loadDomain(const ShareSource& input, const MarginRule& margins, parallel::Communicator& communicator);

}  // namespace vrf::distributed
