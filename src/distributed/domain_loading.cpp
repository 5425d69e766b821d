#include "vrf/distributed/domain_loading.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <exception>
#include <limits>
#include <optional>
#include <span>

#include "vrf/core/error.h"
#include "vrf/distributed/cell_exchange.h"
#include "vrf/distributed/mesh_assembly.h"
#include "vrf/distributed/serialization.h"
#include "vrf/mesh/cell_statistics.h"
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

/// Seconds since `start`, and `start` moved to now: consecutive calls time consecutive steps.
double lap(std::chrono::steady_clock::time_point& start) {
  const auto now = std::chrono::steady_clock::now();
  const double seconds = std::chrono::duration<double>(now - start).count();
  start = now;
  return seconds;
}

// ---- the point-array layout every rank agrees on -------------------------------------------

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
  // The pieces of a share agree on their arrays (readShare checks it): the first with cells speaks.
  const auto withCells = std::find_if(share.pieces.begin(), share.pieces.end(),
                                      [](const mesh::HexMesh& piece) { return !piece.cells.empty(); });
  const bool has = withCells != share.pieces.end();
  w.put<std::uint8_t>(has ? 1 : 0);
  if (has) {
    putLayout(w, layoutOf(withCells->pointData));
    putLayout(w, layoutOf(withCells->cellData));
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
/// The stride runs over the share's cells in piece order, as if the pieces were one mesh.
std::vector<Vec3f> gatherCentroids(const Share& share, std::uint64_t globalCells, Communicator& comm) {
  const std::uint64_t stride = std::max<std::uint64_t>(1, (globalCells + kMaxDecompositionPoints - 1) / kMaxDecompositionPoints);
  std::vector<float> mine;
  std::size_t offset = 0;  // index, in the piece, of its first cell on the stride
  for (const mesh::HexMesh& piece : share.pieces) {
    std::size_t c = offset;
    for (; c < piece.cells.size(); c += stride) {
      const Vec3f p = mesh::cellCentroid(piece, piece.cells[c]);
      mine.insert(mine.end(), {p.x(), p.y(), p.z()});
    }
    offset = c - piece.cells.size();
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

/// mesh::cellBounds inlined for the two per-cell passes of a load (routing, classification), where
/// the out-of-line call with its Eigen min/max was a tenth of the load's instructions. The same
/// min and max in the same order, so the same box.
Bounds3f boxOfCell(const mesh::HexMesh& m, const mesh::Hex& cell) {
  const Vec3f& first = m.points[cell[0]];
  float lx = first.x(), ly = first.y(), lz = first.z();
  float ux = lx, uy = ly, uz = lz;
  for (std::size_t k = 1; k < 8; ++k) {
    const Vec3f& p = m.points[cell[k]];
    lx = std::min(lx, p.x());
    ly = std::min(ly, p.y());
    lz = std::min(lz, p.z());
    ux = std::max(ux, p.x());
    uy = std::max(uy, p.y());
    uz = std::max(uz, p.z());
  }
  Bounds3f box;
  box.lower = Vec3f(lx, ly, lz);
  box.upper = Vec3f(ux, uy, uz);
  return box;
}

// ---- cell messages -------------------------------------------------------------------------
//
// A message to one rank holds, for each piece of the sender's share with cells for that rank, a
// sub-piece: u64 cells, u64 nodes, the nodes' global ids (int64, only when merging by id), their
// coordinates (3 floats), the point arrays, the selected cell arrays, then 8 uint32 corners per
// cell indexing the sub-piece's nodes. No cells for the rank: an empty message.

/// routes[piece][block]: the cells of each piece of a share that block `block` must receive.
using CellRoutes = std::vector<std::vector<std::vector<std::uint32_t>>>;

CellRoutes routeShare(const Share& share, const parallel::KdDecomposition& kd, double margin) {
  CellRoutes routes;
  routes.reserve(share.pieces.size());
  for (const mesh::HexMesh& piece : share.pieces)
    routes.push_back(routeCells(
        kd, piece.cells.size(), [&](std::size_t c) { return boxOfCell(piece, piece.cells[c]); }, margin));
  return routes;
}

/// Serializes a share's cells for one destination at a time, values gathered straight into the
/// message (no staging vector per array).
class MessagePacker {
 public:
  MessagePacker(const Share& share, const std::vector<ArrayLayout>& layout, const std::vector<ArrayLayout>& cellLayout,
                bool byId)
      : share_(share), byId_(byId) {
    std::size_t maxNodes = 0;
    for (const mesh::HexMesh& piece : share.pieces) {
      maxNodes = std::max(maxNodes, piece.nodeCount());
      std::vector<const mesh::DataArray*> point, cell;
      for (const ArrayLayout& a : layout) point.push_back(find(piece.pointData, a, piece.nodeCount(), "point"));
      for (const ArrayLayout& a : cellLayout) cell.push_back(find(piece.cellData, a, piece.cellCount(), "cell"));
      pointArrays_.push_back(std::move(point));
      cellArrays_.push_back(std::move(cell));
    }
    stamp_.assign(maxNodes, UINT32_MAX);
    slot_.assign(maxNodes, 0);
    for (const ArrayLayout& a : layout) nodeBytes_ += static_cast<std::size_t>(a.components) * sizeof(float);
    for (const ArrayLayout& a : cellLayout) cellBytes_ += static_cast<std::size_t>(a.components) * sizeof(float);
    nodeBytes_ += 3 * sizeof(float) + (byId ? sizeof(std::int64_t) : 0);
    cellBytes_ += sizeof(mesh::Hex);
  }

  std::vector<std::byte> pack(const CellRoutes& routes, int block) {
    const auto b = static_cast<std::size_t>(block);
    std::size_t subPieces = 0, bound = sizeof(std::uint64_t);
    for (std::size_t p = 0; p < routes.size(); ++p) {
      const std::size_t cells = routes[p][b].size();
      if (cells == 0) continue;
      ++subPieces;
      // At most 8 new nodes per cell: an upper bound, whose untouched pages cost nothing.
      bound += 2 * sizeof(std::uint64_t) + cells * cellBytes_ + std::min(8 * cells, share_.pieces[p].nodeCount()) * nodeBytes_;
    }
    if (subPieces == 0) return {};
    BinaryWriter w;
    w.reserve(bound);
    w.put<std::uint64_t>(subPieces);
    for (std::size_t p = 0; p < routes.size(); ++p)
      if (!routes[p][b].empty()) packPiece(w, p, routes[p][b]);
    return w.take();
  }

 private:
  static const mesh::DataArray* find(const mesh::FieldSet& set, const ArrayLayout& a, std::size_t tuples,
                                     const char* kind) {
    const mesh::DataArray* array = set.find(a.name);
    if (array == nullptr || array->components != a.components || array->tuples() != tuples)
      throw InternalError(std::string("domain loading: ") + kind + " array '" + a.name + "' missing on a rank with cells");
    return array;
  }

  template <class T>
  static void putGathered(BinaryWriter& w, std::span<const std::uint32_t> indices, const T* values, std::size_t width) {
    std::byte* out = w.extend(indices.size() * width * sizeof(T));
    for (const std::uint32_t i : indices) {
      std::memcpy(out, values + static_cast<std::size_t>(i) * width, width * sizeof(T));
      out += width * sizeof(T);
    }
  }

  void packPiece(BinaryWriter& w, std::size_t p, std::span<const std::uint32_t> cells) {
    const mesh::HexMesh& m = share_.pieces[p];
    const std::uint32_t mark = nextMark_++;
    nodes_.clear();
    for (const std::uint32_t c : cells)
      for (const mesh::NodeId n : m.cells[c])
        if (stamp_[n] != mark) {
          stamp_[n] = mark;
          slot_[n] = static_cast<std::uint32_t>(nodes_.size());
          nodes_.push_back(n);
        }
    w.put<std::uint64_t>(cells.size());
    w.put<std::uint64_t>(nodes_.size());
    const std::span<const std::uint32_t> nodes(nodes_);
    if (byId_) putGathered(w, nodes, m.globalNodeIds.data(), 1);
    static_assert(sizeof(Vec3f) == 3 * sizeof(float));
    putGathered(w, nodes, m.points.front().data(), 3);
    for (const mesh::DataArray* a : pointArrays_[p])
      putGathered(w, nodes, a->values.data(), static_cast<std::size_t>(a->components));
    for (const mesh::DataArray* a : cellArrays_[p])
      putGathered(w, cells, a->values.data(), static_cast<std::size_t>(a->components));
    std::byte* out = w.extend(cells.size() * sizeof(mesh::Hex));
    for (const std::uint32_t c : cells) {
      mesh::Hex corners;
      for (std::size_t k = 0; k < 8; ++k) corners[k] = slot_[m.cells[c][k]];
      std::memcpy(out, corners.data(), sizeof(corners));
      out += sizeof(corners);
    }
  }

  const Share& share_;
  bool byId_;
  std::vector<std::vector<const mesh::DataArray*>> pointArrays_, cellArrays_;  ///< Per piece, in layout order.
  std::vector<std::uint32_t> stamp_, slot_;  ///< Per node: stamp_[n] == mark when n is in the sub-piece.
  std::uint32_t nextMark_ = 0;
  std::vector<std::uint32_t> nodes_;
  std::size_t nodeBytes_ = 0, cellBytes_ = 0;
};

/// The sub-pieces of a message, in place.
std::vector<PieceView> parseMessage(std::span<const std::byte> message, std::size_t pointArrays,
                                    const std::vector<ArrayLayout>& layout, const std::vector<ArrayLayout>& cellLayout,
                                    bool byId, int from) {
  std::vector<PieceView> views;
  if (message.empty()) return views;
  BinaryReader r(message, "domain loading: cell message from rank " + std::to_string(from));
  const std::size_t count = r.getCount(2 * sizeof(std::uint64_t));
  for (std::size_t i = 0; i < count; ++i) {
    PieceView v;
    v.cells = r.getCount(sizeof(mesh::Hex));
    v.nodes = r.getCount(3 * sizeof(float));
    if (byId) v.ids = r.getBytes(v.nodes * sizeof(std::int64_t)).data();
    v.xyz = r.getBytes(v.nodes * 3 * sizeof(float)).data();
    for (std::size_t a = 0; a < pointArrays; ++a)
      v.pointValues.push_back(r.getBytes(v.nodes * static_cast<std::size_t>(layout[a].components) * sizeof(float)).data());
    for (const ArrayLayout& a : cellLayout)
      v.cellValues.push_back(r.getBytes(v.cells * static_cast<std::size_t>(a.components) * sizeof(float)).data());
    v.corners = r.getBytes(v.cells * sizeof(mesh::Hex)).data();
    views.push_back(std::move(v));
  }
  r.expectEnd();
  return views;
}

/// The rank's mesh from the messages it received (in source order, freeing each once merged).
mesh::HexMesh assembleMessages(std::vector<std::vector<std::byte>>& incoming, const std::vector<ArrayLayout>& layout,
                               const std::vector<ArrayLayout>& cellLayout, bool byId, const std::string& source) {
  std::vector<std::vector<PieceView>> views;
  std::size_t nodes = 0, cells = 0;
  std::int64_t minId = std::numeric_limits<std::int64_t>::max(), maxId = std::numeric_limits<std::int64_t>::min();
  for (std::size_t from = 0; from < incoming.size(); ++from) {
    views.push_back(parseMessage(incoming[from], layout.size(), layout, cellLayout, byId, static_cast<int>(from)));
    for (const PieceView& v : views.back()) {
      nodes += v.nodes;
      cells += v.cells;
      if (byId)
        for (std::size_t n = 0; n < v.nodes; ++n) {
          const std::int64_t id = v.id(n);
          minId = std::min(minId, id);
          maxId = std::max(maxId, id);
        }
    }
  }
  MeshAssembler assembler(layout, cellLayout, byId, nodes, cells, minId, maxId, source);
  for (std::size_t from = 0; from < incoming.size(); ++from) {
    for (const PieceView& v : views[from]) assembler.add(v);
    std::vector<PieceView>().swap(views[from]);
    std::vector<std::byte>().swap(incoming[from]);
  }
  return assembler.finish();
}

}  // namespace

LocalDomain loadDomain(const ShareSource& input, const MarginRule& marginRule, Communicator& comm) {
  const int rank = comm.rank(), size = comm.size();
  const std::uint64_t sentBefore = comm.bytesSent();
  LocalDomain domain;
  auto clock = std::chrono::steady_clock::now();

  // 1. Local: read or generate this rank's share; failures are agreed on before any collective.
  Share share;
  std::exception_ptr failure;
  try {
    share = readShare(input, rank, size);
  } catch (...) {
    failure = std::current_exception();
  }
  parallel::agreeOnFailure(comm, failure);
  domain.steps.read = lap(clock);
  domain.source = share.source;
  domain.warnings = std::move(share.warnings);

  // 2. Whole-mesh facts as reductions of the shares' statistics.
  const MeshLayout agreed = agreeOnLayout(share, comm);
  const std::vector<ArrayLayout>& layout = agreed.point;
  mesh::CellStatistics stats;
  for (const mesh::HexMesh& piece : share.pieces) {
    const mesh::CellStatistics p = mesh::measureCells(piece);
    stats.shortestEdgeSum += p.shortestEdgeSum;
    stats.measuredCells += p.measuredCells;
    stats.maxDiagonal = std::max(stats.maxDiagonal, p.maxDiagonal);
    if (!piece.cells.empty()) stats.bounds.extend(p.bounds);
  }
  const std::size_t shareCells = share.cellCount();
  std::array<double, 8> maxima{stats.maxDiagonal,
                               -static_cast<double>(stats.bounds.lower.x()), -static_cast<double>(stats.bounds.lower.y()),
                               -static_cast<double>(stats.bounds.lower.z()), static_cast<double>(stats.bounds.upper.x()),
                               static_cast<double>(stats.bounds.upper.y()), static_cast<double>(stats.bounds.upper.z()),
                               shareCells == 0 ? 0.0 : (share.hasIds ? 0.0 : 1.0)};
  comm.allreduce(maxima, ReduceOp::Max);
  std::array<double, 1> sums{stats.shortestEdgeSum};
  comm.allreduce(sums, ReduceOp::Sum);
  std::array<std::uint64_t, 2> counts{stats.measuredCells, shareCells};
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
  const std::vector<Vec3f> centroids = gatherCentroids(share, domain.globalCells, comm);
  domain.decomposition = std::make_unique<parallel::KdDecomposition>(centroids, std::span<const double>{}, size, domain.bounds);
  const parallel::KdDecomposition& kd = *domain.decomposition;
  domain.steps.decomposition = lap(clock);

  // 4. Send every cell to the ranks whose block grown by the ghost margin it overlaps, one
  //    destination at a time (a ring, as Communicator::alltoall), so that only one outgoing
  //    message exists at once; then build the mesh straight from the messages.
  {
    std::vector<std::vector<std::byte>> incoming(static_cast<std::size_t>(size));
    {
      const CellRoutes routes = routeShare(share, kd, margins.ghost);
      MessagePacker packer(share, layout, cellLayout, byId);
      domain.steps.pack += lap(clock);
      for (int round = 0; round < size; ++round) {
        const int destination = (rank + round) % size, from = (rank - round + size) % size;
        std::vector<std::byte> outgoing = packer.pack(routes, destination);
        domain.steps.pack += lap(clock);
        incoming[static_cast<std::size_t>(from)] =
            round == 0 ? std::move(outgoing) : comm.shift(destination, from, kTagCells, outgoing);
        domain.steps.exchange += lap(clock);
      }
    }
    share = Share{};  // every cell is in a message now
    domain.mesh = assembleMessages(incoming, layout, cellLayout, byId, domain.source);
  }
  domain.steps.assembly = lap(clock);

  // 5. Which cells are core and owned, which nodes are trusted.
  const Bounds3f core = grownBox(kd.boxes()[static_cast<std::size_t>(rank)], margins.core);
  domain.trustedNodes.assign(domain.mesh.nodeCount(), 0);
  domain.ownedCells.assign(domain.mesh.cellCount(), 0);
  std::uint64_t owned = 0;
  for (std::size_t c = 0; c < domain.mesh.cells.size(); ++c) {
    const mesh::Hex& h = domain.mesh.cells[c];
    if (boxesOverlap(core, boxOfCell(domain.mesh, h)))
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
  domain.steps.classify = lap(clock);
  return domain;
}

}  // namespace vrf::distributed
