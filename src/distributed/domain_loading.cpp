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

std::vector<ArrayLayout> layoutOf(const mesh::FieldSet& set) {
  std::vector<ArrayLayout> layout;
  for (const mesh::DataArray& a : set.arrays()) layout.push_back({a.name, a.components, a.sourceType});
  return layout;
}

/// The point arrays and the cell arrays of a share.
struct MeshLayout {
  std::vector<ArrayLayout> point, cell;
};

/// A FieldSet of empty arrays: the layout as the margin rule sees it.
mesh::FieldSet withoutValues(const std::vector<ArrayLayout>& layout) {
  mesh::FieldSet set;
  for (const ArrayLayout& a : layout) set.add(mesh::DataArray{a.name, a.components, {}, a.sourceType});
  return set;
}

std::string describe(const std::vector<ArrayLayout>& layout) {
  std::string s;
  for (const ArrayLayout& a : layout) s += (s.empty() ? "" : ", ") + a.name + "(" + std::to_string(a.components) + ")";
  return s.empty() ? "none" : s;
}

void putLayout(BinaryWriter& w, const std::vector<ArrayLayout>& layout) {
  w.put<std::uint64_t>(layout.size());
  for (const ArrayLayout& a : layout) {
    w.putString(a.name);
    w.put<std::int32_t>(a.components);
    w.put<std::int32_t>(static_cast<std::int32_t>(a.sourceType));
  }
}

std::vector<ArrayLayout> getLayout(BinaryReader& reader) {
  // Each array takes at least its name's length and two int32.
  std::vector<ArrayLayout> layout(reader.getCount(sizeof(std::uint64_t) + 2 * sizeof(std::int32_t)));
  for (ArrayLayout& a : layout) {
    a.name = reader.getString();
    a.components = reader.get<std::int32_t>();
    a.sourceType = static_cast<ScalarType>(reader.get<std::int32_t>());
  }
  return layout;
}

bool sameLayout(const std::vector<ArrayLayout>& a, const std::vector<ArrayLayout>& b) {
  const auto same = [](const ArrayLayout& x, const ArrayLayout& y) {
    return x.name == y.name && x.components == y.components;
  };
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), same);
}

/// The point and cell arrays of the first rank that has cells; InputError when another rank's differ.
MeshLayout agreeOnLayout(const Share& share, Communicator& comm) {
  BinaryWriter w;
  const bool has = !share.mesh.cells.empty();
  w.put<std::uint8_t>(has ? 1 : 0);
  if (has) {
    putLayout(w, layoutOf(share.mesh.pointData));
    putLayout(w, layoutOf(share.mesh.cellData));
  }
  const std::vector<std::vector<std::byte>> all = comm.allgather(w.take(), kTagLayout);
  std::optional<MeshLayout> agreed;
  for (std::size_t r = 0; r < all.size(); ++r) {
    BinaryReader reader(all[r], "domain loading: layout message of rank " + std::to_string(r));
    if (reader.get<std::uint8_t>() == 0) continue;
    MeshLayout layout;
    layout.point = getLayout(reader);
    layout.cell = getLayout(reader);
    reader.expectEnd();
    if (!agreed) {
      agreed = std::move(layout);
      continue;
    }
    if (!sameLayout(layout.point, agreed->point))
      throwInputError(share.source, "point data",
                      "pieces disagree on the point arrays: " + describe(agreed->point) + " vs " +
                          describe(layout.point));
    if (!sameLayout(layout.cell, agreed->cell))
      throwInputError(share.source, "cell data",
                      "pieces disagree on the cell arrays: " + describe(agreed->cell) + " vs " + describe(layout.cell));
  }
  return agreed.value_or(MeshLayout{});
}

/// The cell arrays of `layout` that `names` asks for (InternalError for a name it lacks).
std::vector<ArrayLayout> selectCellArrays(const std::vector<ArrayLayout>& layout,
                                          const std::vector<std::string>& names) {
  std::vector<ArrayLayout> selected;
  for (const std::string& name : names) {
    const auto it = std::find_if(layout.begin(), layout.end(), [&](const ArrayLayout& a) { return a.name == name; });
    if (it == layout.end())
      throw InternalError("domain loading: the margin rule asks for a cell array '" + name + "' the mesh lacks");
    if (std::none_of(selected.begin(), selected.end(), [&](const ArrayLayout& a) { return a.name == name; }))
      selected.push_back(*it);
  }
  return selected;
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
                                 const std::vector<ArrayLayout>& cellLayout, std::span<const std::uint32_t> cells,
                                 std::vector<std::uint32_t>& stamp, std::vector<std::uint32_t>& slot,
                                 std::uint32_t mark) {
  const mesh::HexMesh& m = share.mesh;
  std::vector<std::uint32_t> nodes;
  for (const std::uint32_t c : cells)
    for (const mesh::NodeId n : m.cells[c])
      if (stamp[n] != mark) {
        stamp[n] = mark;
        slot[n] = static_cast<std::uint32_t>(nodes.size());
        nodes.push_back(n);
      }
  // Bulk copies into a writer sized up front: one put per node or corner (millions of them for a
  // large share) each grew the buffer.
  std::size_t bytes = 2 * sizeof(std::uint64_t) + nodes.size() * (sizeof(std::int64_t) + 3 * sizeof(float)) +
                      cells.size() * sizeof(mesh::Hex);
  for (const ArrayLayout& a : layout) bytes += nodes.size() * static_cast<std::size_t>(a.components) * sizeof(float);
  for (const ArrayLayout& a : cellLayout) bytes += cells.size() * static_cast<std::size_t>(a.components) * sizeof(float);
  BinaryWriter w;
  w.reserve(bytes);
  w.put<std::uint64_t>(cells.size());
  w.put<std::uint64_t>(nodes.size());
  {
    std::vector<std::int64_t> ids(nodes.size(), 0);
    if (share.hasIds)
      for (std::size_t i = 0; i < nodes.size(); ++i) ids[i] = m.globalNodeIds[nodes[i]];
    w.putSpan(std::span<const std::int64_t>(ids));
  }
  {
    std::vector<float> xyz(3 * nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) std::copy_n(m.points[nodes[i]].data(), 3, xyz.data() + 3 * i);
    w.putSpan(std::span<const float>(xyz));
  }
  for (const ArrayLayout& a : layout) {
    const mesh::DataArray* array = m.pointData.find(a.name);
    if (array == nullptr || array->components != a.components)
      throw InternalError("domain loading: point array '" + a.name + "' missing on a rank with cells");
    const auto comps = static_cast<std::size_t>(a.components);
    std::vector<float> values(comps * nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i)
      std::copy_n(array->values.data() + nodes[i] * comps, comps, values.data() + comps * i);
    w.putSpan(std::span<const float>(values));
  }
  for (const ArrayLayout& a : cellLayout) {
    const mesh::DataArray* array = m.cellData.find(a.name);
    if (array == nullptr || array->components != a.components)
      throw InternalError("domain loading: cell array '" + a.name + "' missing on a rank with cells");
    const auto comps = static_cast<std::size_t>(a.components);
    std::vector<float> values(comps * cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i)
      std::copy_n(array->values.data() + cells[i] * comps, comps, values.data() + comps * i);
    w.putSpan(std::span<const float>(values));
  }
  std::vector<std::uint32_t> corners(8 * cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i)
    for (std::size_t k = 0; k < 8; ++k) corners[8 * i + k] = slot[m.cells[cells[i]][k]];
  w.putSpan(std::span<const std::uint32_t>(corners));
  return w.take();
}

/// The mesh piece one message carries; global ids kept when `byId`.
mesh::HexMesh unpackCells(std::span<const std::byte> message, const std::vector<ArrayLayout>& layout,
                          const std::vector<ArrayLayout>& cellLayout, bool byId, int from) {
  BinaryReader r(message, "domain loading: cell message from rank " + std::to_string(from));
  mesh::HexMesh piece;
  const std::size_t cells = r.getCount(8 * sizeof(std::uint32_t));
  const std::size_t nodes = r.getCount(sizeof(std::int64_t) + 3 * sizeof(float));
  std::vector<std::int64_t> ids(nodes);
  r.getSpan(std::span<std::int64_t>(ids));
  if (byId) piece.globalNodeIds = std::move(ids);
  {
    std::vector<float> xyz(3 * nodes);
    r.getSpan(std::span<float>(xyz));
    piece.points.resize(nodes);
    for (std::size_t i = 0; i < nodes; ++i) piece.points[i] = Vec3f(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  }
  for (const ArrayLayout& a : layout) {
    mesh::DataArray array{a.name, a.components, {}, a.sourceType};
    array.values.resize(nodes * static_cast<std::size_t>(a.components));
    r.getSpan(std::span<float>(array.values));
    piece.pointData.add(std::move(array));
  }
  for (const ArrayLayout& a : cellLayout) {
    mesh::DataArray array{a.name, a.components, {}, a.sourceType};
    array.values.resize(cells * static_cast<std::size_t>(a.components));
    r.getSpan(std::span<float>(array.values));
    piece.cellData.add(std::move(array));
  }
  piece.cells.resize(cells);
  std::vector<std::uint32_t> corners(8 * cells);
  r.getSpan(std::span<std::uint32_t>(corners));
  for (std::size_t c = 0; c < cells; ++c)
    for (std::size_t k = 0; k < 8; ++k) {
      const std::uint32_t n = corners[8 * c + k];
      if (n >= nodes) throw InternalError("domain loading: bad node index in the cell message from rank " + std::to_string(from));
      piece.cells[c][k] = n;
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
  const MeshLayout agreed = agreeOnLayout(share, comm);
  const std::vector<ArrayLayout>& layout = agreed.point;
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
  const DomainMargins margins = marginRule(WholeMeshFacts{domain.bounds, domain.defaultStep, maxima[0], domain.globalCells,
                                                          withoutValues(agreed.point), withoutValues(agreed.cell)});
  const std::vector<ArrayLayout> cellLayout = selectCellArrays(agreed.cell, margins.cellArrays);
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
          return packCells(share, layout, cellLayout, cells, stamp, slot, static_cast<std::uint32_t>(block));
        },
        [&] { share = Share{}; },  // the share is in the messages now
        kTagCells);
    std::vector<mesh::HexMesh> pieces;
    for (std::size_t from = 0; from < incoming.size(); ++from)
      if (!incoming[from].empty()) pieces.push_back(unpackCells(incoming[from], layout, cellLayout, byId, static_cast<int>(from)));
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
