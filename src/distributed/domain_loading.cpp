#include "vrf/distributed/domain_loading.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <exception>
#include <optional>
#include <span>

#include "vrf/core/error.h"
#include "vrf/distributed/cell_exchange.h"
#include "vrf/distributed/serialization.h"
#include "vrf/mesh/cell_statistics.h"
#include "vrf/mesh/node_merge.h"
#include "vrf/parallel/collective_failure.h"

namespace vrf::distributed {
namespace {

using parallel::Communicator;
using parallel::ReduceOp;

// Tags of the collectives below (distinct from binary swap's).
constexpr int kTagLayout = 201;
constexpr int kTagCentroids = 202;
constexpr int kTagCells = 203;

/// The decomposition is built from at most this many centroids (a regular subsample).
constexpr std::uint64_t kMaxDecompositionPoints = std::uint64_t{1} << 18;

// ---- the point-array layout every rank agrees on -------------------------------------------

struct ArrayLayout {
  std::string name;
  int components = 1;
  ScalarType sourceType = ScalarType::Float32;
};

std::vector<ArrayLayout> layoutOf(const mesh::HexMesh& m) {
  std::vector<ArrayLayout> layout;
  for (const mesh::DataArray& a : m.pointData.arrays()) layout.push_back({a.name, a.components, a.sourceType});
  return layout;
}

std::string describe(const std::vector<ArrayLayout>& layout) {
  std::string s;
  for (const ArrayLayout& a : layout) s += (s.empty() ? "" : ", ") + a.name + "(" + std::to_string(a.components) + ")";
  return s.empty() ? "none" : s;
}

/// The point arrays of the first rank that has cells; InputError when another rank's differ.
std::vector<ArrayLayout> agreeOnLayout(const Share& share, Communicator& comm) {
  BinaryWriter w;
  const bool has = !share.mesh.cells.empty();
  w.put<std::uint8_t>(has ? 1 : 0);
  if (has) {
    const std::vector<ArrayLayout> layout = layoutOf(share.mesh);
    w.put<std::uint64_t>(layout.size());
    for (const ArrayLayout& a : layout) {
      w.putString(a.name);
      w.put<std::int32_t>(a.components);
      w.put<std::int32_t>(static_cast<std::int32_t>(a.sourceType));
    }
  }
  const std::vector<std::vector<std::byte>> all = comm.allgather(w.take(), kTagLayout);
  std::optional<std::vector<ArrayLayout>> agreed;
  for (std::size_t r = 0; r < all.size(); ++r) {
    BinaryReader reader(all[r], "domain loading: layout message of rank " + std::to_string(r));
    if (reader.get<std::uint8_t>() == 0) continue;
    // Each array takes at least its name's length and two int32.
    std::vector<ArrayLayout> layout(reader.getCount(sizeof(std::uint64_t) + 2 * sizeof(std::int32_t)));
    for (ArrayLayout& a : layout) {
      a.name = reader.getString();
      a.components = reader.get<std::int32_t>();
      a.sourceType = static_cast<ScalarType>(reader.get<std::int32_t>());
    }
    reader.expectEnd();
    if (!agreed) {
      agreed = std::move(layout);
    } else if (layout.size() != agreed->size() ||
               !std::equal(layout.begin(), layout.end(), agreed->begin(),
                           [](const ArrayLayout& a, const ArrayLayout& b) { return a.name == b.name && a.components == b.components; })) {
      throwInputError(share.source, "point data",
                      "pieces disagree on the point arrays: " + describe(*agreed) + " vs " + describe(layout));
    }
  }
  return agreed.value_or(std::vector<ArrayLayout>{});
}

// ---- decomposition ------------------------------------------------------------------------

/// Subsampled centroids of every rank's cells, concatenated in rank order (the same on all ranks).
std::vector<Vec3f> gatherCentroids(const mesh::HexMesh& share, std::uint64_t globalCells, Communicator& comm) {
  const std::uint64_t stride = std::max<std::uint64_t>(1, (globalCells + kMaxDecompositionPoints - 1) / kMaxDecompositionPoints);
  std::vector<float> mine;
  for (std::size_t c = 0; c < share.cells.size(); c += stride) {
    const Vec3f p = mesh::cellCentroid(share, share.cells[c]);
    mine.insert(mine.end(), {p.x(), p.y(), p.z()});
  }
  const auto all = comm.allgather(std::as_bytes(std::span<const float>(mine)), kTagCentroids);
  std::vector<Vec3f> points;
  for (const std::vector<std::byte>& bytes : all) {
    std::vector<float> xyz(bytes.size() / sizeof(float));
    if (!bytes.empty()) std::memcpy(xyz.data(), bytes.data(), xyz.size() * sizeof(float));
    for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) points.emplace_back(xyz[i], xyz[i + 1], xyz[i + 2]);
  }
  return points;
}

// ---- cell messages -------------------------------------------------------------------------

/// Serializes `cells` of `share` with their nodes (ids, coordinates, point values, in that order).
/// `stamp`/`slot` are per-node scratch: stamp[n] == mark when node n is already in this message.
std::vector<std::byte> packCells(const Share& share, const std::vector<ArrayLayout>& layout,
                                 std::span<const std::uint32_t> cells, std::vector<std::uint32_t>& stamp,
                                 std::vector<std::uint32_t>& slot, std::uint32_t mark) {
  const mesh::HexMesh& m = share.mesh;
  std::vector<std::uint32_t> nodes;
  for (const std::uint32_t c : cells)
    for (const mesh::NodeId n : m.cells[c])
      if (stamp[n] != mark) {
        stamp[n] = mark;
        slot[n] = static_cast<std::uint32_t>(nodes.size());
        nodes.push_back(n);
      }
  BinaryWriter w;
  w.put<std::uint64_t>(cells.size());
  w.put<std::uint64_t>(nodes.size());
  for (const std::uint32_t n : nodes) w.put<std::int64_t>(share.hasIds ? m.globalNodeIds[n] : 0);
  for (const std::uint32_t n : nodes) w.putSpan(std::span<const float>(m.points[n].data(), 3));
  for (const ArrayLayout& a : layout) {
    const mesh::DataArray* array = m.pointData.find(a.name);
    if (array == nullptr || array->components != a.components)
      throw InternalError("domain loading: point array '" + a.name + "' missing on a rank with cells");
    const auto comps = static_cast<std::size_t>(a.components);
    for (const std::uint32_t n : nodes) w.putSpan(std::span<const float>(array->values.data() + n * comps, comps));
  }
  for (const std::uint32_t c : cells)
    for (const mesh::NodeId n : m.cells[c]) w.put<std::uint32_t>(slot[n]);
  return w.take();
}

/// The mesh piece one message carries; global ids kept when `byId`.
mesh::HexMesh unpackCells(std::span<const std::byte> message, const std::vector<ArrayLayout>& layout, bool byId,
                          int from) {
  BinaryReader r(message, "domain loading: cell message from rank " + std::to_string(from));
  mesh::HexMesh piece;
  const std::size_t cells = r.getCount(8 * sizeof(std::uint32_t));
  const std::size_t nodes = r.getCount(sizeof(std::int64_t) + 3 * sizeof(float));
  std::vector<std::int64_t> ids(nodes);
  r.getSpan(std::span<std::int64_t>(ids));
  if (byId) piece.globalNodeIds = std::move(ids);
  piece.points.resize(nodes);
  for (Vec3f& p : piece.points) r.getSpan(std::span<float>(p.data(), 3));
  for (const ArrayLayout& a : layout) {
    mesh::DataArray array{a.name, a.components, {}, a.sourceType};
    array.values.resize(nodes * static_cast<std::size_t>(a.components));
    r.getSpan(std::span<float>(array.values));
    piece.pointData.add(std::move(array));
  }
  piece.cells.resize(cells);
  for (mesh::Hex& cell : piece.cells)
    for (mesh::NodeId& n : cell) {
      n = r.get<std::uint32_t>();
      if (n >= nodes) throw InternalError("domain loading: bad node index in the cell message from rank " + std::to_string(from));
    }
  r.expectEnd();
  return piece;
}

}  // namespace

LocalDomain loadDomain(const ShareSource& input, const MarginRule& marginRule, Communicator& comm) {
  const int rank = comm.rank(), size = comm.size();
  const std::uint64_t sentBefore = comm.bytesSent();
  LocalDomain domain;

  // 1. Local: read or generate this rank's share; failures are agreed on before any collective.
  Share share;
  std::exception_ptr failure;
  try {
    share = readShare(input, rank, size);
  } catch (...) {
    failure = std::current_exception();
  }
  parallel::agreeOnFailure(comm, failure);
  domain.source = share.source;
  domain.warnings = std::move(share.warnings);

  // 2. Whole-mesh facts as reductions of the shares' statistics.
  const std::vector<ArrayLayout> layout = agreeOnLayout(share, comm);
  const mesh::CellStatistics stats = mesh::measureCells(share.mesh);
  std::array<double, 8> maxima{stats.maxDiagonal,
                               -static_cast<double>(stats.bounds.lower.x()), -static_cast<double>(stats.bounds.lower.y()),
                               -static_cast<double>(stats.bounds.lower.z()), static_cast<double>(stats.bounds.upper.x()),
                               static_cast<double>(stats.bounds.upper.y()), static_cast<double>(stats.bounds.upper.z()),
                               share.mesh.cells.empty() ? 0.0 : (share.hasIds ? 0.0 : 1.0)};
  comm.allreduce(maxima, ReduceOp::Max);
  std::array<double, 1> sums{stats.shortestEdgeSum};
  comm.allreduce(sums, ReduceOp::Sum);
  std::array<std::uint64_t, 2> counts{stats.measuredCells, share.mesh.cellCount()};
  comm.allreduce(counts, ReduceOp::Sum);
  domain.globalCells = counts[1];
  if (domain.globalCells == 0) throwInputError(share.source, "cells", "the mesh has no cells to render");
  domain.bounds.lower = Vec3f(static_cast<float>(-maxima[1]), static_cast<float>(-maxima[2]), static_cast<float>(-maxima[3]));
  domain.bounds.upper = Vec3f(static_cast<float>(maxima[4]), static_cast<float>(maxima[5]), static_cast<float>(maxima[6]));
  mesh::CellStatistics whole;
  whole.shortestEdgeSum = sums[0];
  whole.measuredCells = counts[0];
  domain.defaultStep = whole.defaultStep();
  const bool byId = maxima[7] == 0.0;  // every rank with cells has global ids
  const DomainMargins margins = marginRule(WholeMeshFacts{domain.bounds, domain.defaultStep, maxima[0], domain.globalCells});
  if (!(margins.core >= 0.0) || !(margins.ghost >= margins.core))
    throw InternalError("domain loading: margins must satisfy 0 <= core <= ghost");

  // 3. The decomposition, identical on every rank.
  const std::vector<Vec3f> centroids = gatherCentroids(share.mesh, domain.globalCells, comm);
  domain.decomposition = std::make_unique<parallel::KdDecomposition>(centroids, std::span<const double>{}, size, domain.bounds);
  const parallel::KdDecomposition& kd = *domain.decomposition;

  // 4. Send every cell to the ranks whose block grown by the ghost margin it overlaps.
  {
    std::vector<std::uint32_t> stamp(share.mesh.nodeCount(), UINT32_MAX), slot(share.mesh.nodeCount(), 0);
    const std::vector<std::vector<std::byte>> incoming = exchangeCells(
        comm, kd, share.mesh.cells.size(),
        [&](std::size_t c) { return mesh::cellBounds(share.mesh, share.mesh.cells[c]); }, margins.ghost,
        [&](int block, std::span<const std::uint32_t> cells) {
          return packCells(share, layout, cells, stamp, slot, static_cast<std::uint32_t>(block));
        },
        [&] { share = Share{}; },  // the share is in the messages now
        kTagCells);
    std::vector<mesh::HexMesh> pieces;
    for (std::size_t from = 0; from < incoming.size(); ++from)
      if (!incoming[from].empty()) pieces.push_back(unpackCells(incoming[from], layout, byId, static_cast<int>(from)));
    domain.mesh = mesh::mergeSharedNodes(std::move(pieces), domain.source);
  }

  // 5. Which cells are core and owned, which nodes are trusted.
  const Bounds3f core = grownBox(kd.boxes()[static_cast<std::size_t>(rank)], margins.core);
  domain.trustedNodes.assign(domain.mesh.nodeCount(), 0);
  domain.ownedCells.assign(domain.mesh.cellCount(), 0);
  std::uint64_t owned = 0;
  for (std::size_t c = 0; c < domain.mesh.cells.size(); ++c) {
    const mesh::Hex& h = domain.mesh.cells[c];
    if (boxesOverlap(core, mesh::cellBounds(domain.mesh, h)))
      for (const mesh::NodeId n : h) domain.trustedNodes[n] = 1;
    if (kd.locate(mesh::cellCentroid(domain.mesh, h)) == rank) {
      domain.ownedCells[c] = 1;
      ++owned;
    }
  }
  // Every cell is owned by exactly one rank: the ranks together hold the whole mesh.
  const std::uint64_t ownedTotal = comm.allreduce(owned, ReduceOp::Sum);
  if (ownedTotal != domain.globalCells)
    throw InternalError("domain loading: ranks own " + std::to_string(ownedTotal) + " cells of " +
                        std::to_string(domain.globalCells));
  domain.bytesSent = comm.bytesSent() - sentBefore;
  return domain;
}

}  // namespace vrf::distributed
