#include "vrf/render/domain_partition.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <exception>
#include <optional>
#include <span>
#include <unordered_map>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/gen/generator.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/pvtu_reader.h"
#include "vrf/mesh/cell_statistics.h"
#include "vrf/mesh/submesh.h"
#include "vrf/parallel/collective_failure.h"
#include "vrf/render/scene_input.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;
using parallel::Communicator;
using parallel::ReduceOp;

// Tags of the collectives below (distinct from binary swap's).
constexpr int kTagLayout = 201;
constexpr int kTagCentroids = 202;
constexpr int kTagCells = 203;

/// The decomposition is built from at most this many centroids (a regular subsample).
constexpr std::uint64_t kMaxDecompositionPoints = std::uint64_t{1} << 18;

/// What one rank read or generated: a disjoint share of the cells.
struct SourcePart {
  mesh::HexMesh mesh;
  bool hasIds = false;  ///< mesh.globalNodeIds identifies nodes across ranks.
  std::string source;
  std::vector<std::string> warnings;
};

std::size_t shareBegin(std::uint64_t count, int rank, int size) {
  return static_cast<std::size_t>(count * static_cast<std::uint64_t>(rank) / static_cast<std::uint64_t>(size));
}

/// Reads or generates this rank's share. Local work only (no communication).
SourcePart readSourcePart(const InputDesc& input, const DomainLoadOptions& options, int rank, int size) {
  SourcePart part;
  if (!input.generator.empty()) {
    const gen::Dataset dataset(generatorOptions(input));
    const std::uint64_t cells = dataset.shape().cellCount();
    part.mesh = dataset.toMeshPart(shareBegin(cells, rank, size), shareBegin(cells, rank + 1, size));
    part.hasIds = true;
    part.source = "generator " + input.generator;
    return part;
  }
  const fs::path path = resolveInputPath(options.sceneDirectory, input.file);
  part.source = path.string();
  if (io::isPartitionedMeshPath(path)) {
    const std::vector<fs::path> pieces = io::parsePvtuPieceList(readWholeFile(path), path);
    std::vector<mesh::HexMesh> mine;
    bool allIds = true;
    for (std::size_t i = static_cast<std::size_t>(rank); i < pieces.size(); i += static_cast<std::size_t>(size)) {
      if (!fs::exists(pieces[i]))
        throwInputError(path.string(), "piece " + std::to_string(i), "cannot open '" + pieces[i].string() + "'");
      io::LoadedMesh loaded = io::readMesh(pieces[i], {options.validation});
      for (std::string& w : loaded.warnings) part.warnings.push_back(std::move(w));
      allIds = allIds && !loaded.mesh.globalNodeIds.empty();
      mine.push_back(std::move(loaded.mesh));
    }
    part.hasIds = allIds;
    if (!mine.empty()) part.mesh = io::mergePieces(std::move(mine), path.string());
    if (!part.hasIds) part.mesh.globalNodeIds.clear();
    return part;
  }
  io::LoadedMesh loaded = io::readMesh(path, {options.validation});
  // Every rank read the same file: one of them reports its warnings.
  if (rank == 0) part.warnings = std::move(loaded.warnings);
  const std::uint64_t cells = loaded.mesh.cellCount();
  loaded.mesh.globalNodeIds.clear();  // the file's own node order identifies its nodes
  part.mesh = mesh::extractCells(loaded.mesh, shareBegin(cells, rank, size), shareBegin(cells, rank + 1, size));
  part.hasIds = true;
  return part;
}

// ---- byte buffers --------------------------------------------------------------------------

class ByteWriter {
 public:
  template <class T>
  void put(const T& value) {
    append(std::as_bytes(std::span<const T>(&value, 1)));
  }
  template <class T>
  void putSpan(std::span<const T> values) {
    append(std::as_bytes(values));
  }
  void putString(const std::string& s) {
    put<std::uint64_t>(s.size());
    append(std::as_bytes(std::span<const char>(s.data(), s.size())));
  }
  std::vector<std::byte> take() { return std::move(bytes_); }

 private:
  void append(std::span<const std::byte> b) { bytes_.insert(bytes_.end(), b.begin(), b.end()); }
  std::vector<std::byte> bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::byte> bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    T value;
    std::memcpy(&value, take(sizeof(T)).data(), sizeof(T));
    return value;
  }
  template <class T>
  void getSpan(std::span<T> out) {
    const std::span<const std::byte> b = take(out.size_bytes());
    if (!b.empty()) std::memcpy(out.data(), b.data(), b.size());
  }
  std::string getString() {
    const auto n = static_cast<std::size_t>(get<std::uint64_t>());
    const std::span<const std::byte> b = take(n);
    return std::string(reinterpret_cast<const char*>(b.data()), n);
  }
  bool done() const { return offset_ == bytes_.size(); }

 private:
  std::span<const std::byte> take(std::size_t n) {
    if (n > bytes_.size() - offset_) throw InternalError("domain partition: truncated message");
    const std::span<const std::byte> b = bytes_.subspan(offset_, n);
    offset_ += n;
    return b;
  }
  std::span<const std::byte> bytes_;
  std::size_t offset_ = 0;
};

// ---- the point-array layout every rank agrees on -------------------------------------------

struct ArrayLayout {
  std::string name;
  int components = 1;
  ScalarType sourceType = ScalarType::Float32;
  bool operator==(const ArrayLayout&) const = default;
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
std::vector<ArrayLayout> agreeOnLayout(const SourcePart& part, Communicator& comm, const std::string& source) {
  ByteWriter w;
  const bool has = !part.mesh.cells.empty();
  w.put<std::uint8_t>(has ? 1 : 0);
  if (has) {
    const std::vector<ArrayLayout> layout = layoutOf(part.mesh);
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
    ByteReader reader(all[r]);
    if (reader.get<std::uint8_t>() == 0) continue;
    std::vector<ArrayLayout> layout(static_cast<std::size_t>(reader.get<std::uint64_t>()));
    for (ArrayLayout& a : layout) {
      a.name = reader.getString();
      a.components = reader.get<std::int32_t>();
      a.sourceType = static_cast<ScalarType>(reader.get<std::int32_t>());
    }
    if (!agreed) {
      agreed = std::move(layout);
    } else if (layout.size() != agreed->size() ||
               !std::equal(layout.begin(), layout.end(), agreed->begin(),
                           [](const ArrayLayout& a, const ArrayLayout& b) { return a.name == b.name && a.components == b.components; })) {
      throwInputError(source, "point data",
                      "pieces disagree on the point arrays: " + describe(*agreed) + " vs " + describe(layout));
    }
  }
  return agreed.value_or(std::vector<ArrayLayout>{});
}

// ---- decomposition ------------------------------------------------------------------------

Bounds3f grown(const Bounds3f& b, double margin) {
  Bounds3f g = b;
  const auto m = static_cast<float>(margin);
  g.lower.array() -= m;
  g.upper.array() += m;
  return g;
}

bool overlaps(const Bounds3f& a, const Bounds3f& b) {
  return (a.lower.array() <= b.upper.array()).all() && (b.lower.array() <= a.upper.array()).all();
}

/// Blocks whose box grown by `margin` overlaps `cell` (a walk down the k-d tree).
void blocksNear(const parallel::KdDecomposition& kd, const Bounds3f& cell, double margin, std::vector<int>& out) {
  out.clear();
  const std::vector<parallel::KdNode>& nodes = kd.nodes();
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const parallel::KdNode& node = nodes[static_cast<std::size_t>(stack[--top])];
    if (!overlaps(grown(node.box, margin), cell)) continue;
    if (node.isLeaf()) {
      out.push_back(node.firstBlock);
    } else if (top + 2 <= 128) {
      stack[top++] = node.upper;
      stack[top++] = node.lower;
    } else {
      throw InternalError("domain partition: k-d tree deeper than expected");
    }
  }
}

/// Subsampled centroids of every rank's cells, concatenated in rank order (the same on all ranks).
std::vector<Vec3f> gatherCentroids(const mesh::HexMesh& part, std::uint64_t globalCells, Communicator& comm) {
  const std::uint64_t stride = std::max<std::uint64_t>(1, (globalCells + kMaxDecompositionPoints - 1) / kMaxDecompositionPoints);
  std::vector<float> mine;
  for (std::size_t c = 0; c < part.cells.size(); c += stride) {
    const Vec3f p = mesh::cellCentroid(part, part.cells[c]);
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

// ---- cell exchange -------------------------------------------------------------------------

/// Serializes `cells` of `part` with their nodes (keys, coordinates, point values).
std::vector<std::byte> packCells(const SourcePart& part, const std::vector<ArrayLayout>& layout,
                                 const std::vector<std::uint32_t>& cells, std::vector<std::uint32_t>& stamp,
                                 std::vector<std::uint32_t>& slot, std::uint32_t mark) {
  const mesh::HexMesh& m = part.mesh;
  std::vector<std::uint32_t> nodes;
  for (const std::uint32_t c : cells)
    for (const mesh::NodeId n : m.cells[c])
      if (stamp[n] != mark) {
        stamp[n] = mark;
        slot[n] = static_cast<std::uint32_t>(nodes.size());
        nodes.push_back(n);
      }
  ByteWriter w;
  w.put<std::uint64_t>(cells.size());
  w.put<std::uint64_t>(nodes.size());
  for (const std::uint32_t n : nodes) w.put<std::int64_t>(part.hasIds ? m.globalNodeIds[n] : 0);
  for (const std::uint32_t n : nodes) w.putSpan(std::span<const float>(m.points[n].data(), 3));
  for (const ArrayLayout& a : layout) {
    const mesh::DataArray* array = m.pointData.find(a.name);
    if (array == nullptr || array->components != a.components)
      throw InternalError("domain partition: point array '" + a.name + "' missing on a rank with cells");
    const auto comps = static_cast<std::size_t>(a.components);
    for (const std::uint32_t n : nodes) w.putSpan(std::span<const float>(array->values.data() + n * comps, comps));
  }
  for (const std::uint32_t c : cells)
    for (const mesh::NodeId n : m.cells[c]) w.put<std::uint32_t>(slot[n]);
  return w.take();
}

/// A node's identity across ranks: its global id, or its exact coordinates (-0 equal to +0).
struct NodeKey {
  std::uint64_t a = 0, b = 0;
  bool operator==(const NodeKey&) const = default;
};
struct NodeKeyHash {
  std::size_t operator()(const NodeKey& k) const {
    std::uint64_t h = k.a * 0x9E3779B97F4A7C15ull;
    h ^= k.b + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};
NodeKey keyOf(bool byId, std::int64_t id, const float* xyz) {
  if (byId) return {static_cast<std::uint64_t>(id), 0};
  const auto bits = [](float v) { return std::bit_cast<std::uint32_t>(v == 0.0f ? 0.0f : v); };
  return {(std::uint64_t{bits(xyz[0])} << 32) | bits(xyz[1]), std::uint64_t{bits(xyz[2])} | (std::uint64_t{1} << 63)};
}

/// Builds the local mesh from the messages of every rank, merging shared nodes.
mesh::HexMesh unpackCells(const std::vector<std::vector<std::byte>>& messages, const std::vector<ArrayLayout>& layout,
                          bool byId) {
  mesh::HexMesh local;
  std::vector<mesh::DataArray> arrays;
  for (const ArrayLayout& a : layout) arrays.push_back({a.name, a.components, {}, a.sourceType});
  std::unordered_map<NodeKey, std::uint32_t, NodeKeyHash> index;
  std::vector<std::uint32_t> map;
  std::vector<std::int64_t> ids;
  std::vector<float> xyz, values;
  for (const std::vector<std::byte>& message : messages) {
    if (message.empty()) continue;
    ByteReader r(message);
    const auto cells = static_cast<std::size_t>(r.get<std::uint64_t>());
    const auto nodes = static_cast<std::size_t>(r.get<std::uint64_t>());
    ids.resize(nodes);
    xyz.resize(3 * nodes);
    r.getSpan(std::span<std::int64_t>(ids));
    r.getSpan(std::span<float>(xyz));
    map.resize(nodes);
    std::vector<std::uint32_t> fresh;  // the message's nodes this rank had not seen yet
    for (std::size_t i = 0; i < nodes; ++i) {
      const auto [it, inserted] = index.try_emplace(keyOf(byId, ids[i], &xyz[3 * i]),
                                                    static_cast<std::uint32_t>(local.points.size()));
      map[i] = it->second;
      if (inserted) {
        local.points.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
        if (byId) local.globalNodeIds.push_back(ids[i]);
        fresh.push_back(static_cast<std::uint32_t>(i));
      }
    }
    for (std::size_t a = 0; a < layout.size(); ++a) {
      const auto comps = static_cast<std::size_t>(layout[a].components);
      values.resize(nodes * comps);
      r.getSpan(std::span<float>(values));
      // A merged node keeps the values of its first appearance (as io::mergePieces does).
      for (const std::uint32_t i : fresh)
        arrays[a].values.insert(arrays[a].values.end(), values.begin() + static_cast<std::ptrdiff_t>(i * comps),
                                values.begin() + static_cast<std::ptrdiff_t>((i + 1) * comps));
    }
    const std::size_t firstCell = local.cells.size();
    local.cells.resize(firstCell + cells);
    for (std::size_t c = 0; c < cells; ++c)
      for (std::size_t k = 0; k < 8; ++k) {
        const auto n = r.get<std::uint32_t>();
        if (n >= nodes) throw InternalError("domain partition: bad node index in a message");
        local.cells[firstCell + c][k] = map[n];
      }
    if (!r.done()) throw InternalError("domain partition: trailing bytes in a message");
  }
  for (mesh::DataArray& a : arrays) local.pointData.add(std::move(a));
  return local;
}

}  // namespace

LocalDomain loadDomain(const InputDesc& input, const DomainLoadOptions& options, Communicator& comm) {
  const int rank = comm.rank(), size = comm.size();
  const std::uint64_t sentBefore = comm.bytesSent();
  LocalDomain domain;

  // 1. Local: read or generate this rank's share; failures are agreed on before any collective.
  SourcePart part;
  std::exception_ptr failure;
  try {
    part = readSourcePart(input, options, rank, size);
  } catch (...) {
    failure = std::current_exception();
  }
  parallel::agreeOnFailure(comm, failure);
  domain.source = part.source;
  domain.warnings = std::move(part.warnings);

  // 2. Whole-mesh facts as reductions of the shares' statistics.
  const std::vector<ArrayLayout> layout = agreeOnLayout(part, comm, part.source);
  const mesh::CellStatistics stats = mesh::measureCells(part.mesh);
  std::array<double, 8> maxima{stats.maxDiagonal,
                               -static_cast<double>(stats.bounds.lower.x()), -static_cast<double>(stats.bounds.lower.y()),
                               -static_cast<double>(stats.bounds.lower.z()), static_cast<double>(stats.bounds.upper.x()),
                               static_cast<double>(stats.bounds.upper.y()), static_cast<double>(stats.bounds.upper.z()),
                               part.mesh.cells.empty() ? 0.0 : (part.hasIds ? 0.0 : 1.0)};
  comm.allreduce(maxima, ReduceOp::Max);
  std::array<double, 1> sums{stats.shortestEdgeSum};
  comm.allreduce(sums, ReduceOp::Sum);
  std::array<std::uint64_t, 2> counts{stats.measuredCells, part.mesh.cellCount()};
  comm.allreduce(counts, ReduceOp::Sum);
  domain.globalCells = counts[1];
  if (domain.globalCells == 0) throwInputError(part.source, "cells", "the mesh has no cells to render");
  domain.bounds.lower = Vec3f(static_cast<float>(-maxima[1]), static_cast<float>(-maxima[2]), static_cast<float>(-maxima[3]));
  domain.bounds.upper = Vec3f(static_cast<float>(maxima[4]), static_cast<float>(maxima[5]), static_cast<float>(maxima[6]));
  mesh::CellStatistics whole;
  whole.shortestEdgeSum = sums[0];
  whole.measuredCells = counts[0];
  domain.defaultStep = whole.defaultStep();
  const bool byId = maxima[7] == 0.0;  // every rank with cells has global ids

  // 3. The decomposition, identical on every rank.
  const std::vector<Vec3f> centroids = gatherCentroids(part.mesh, domain.globalCells, comm);
  domain.decomposition = std::make_unique<parallel::KdDecomposition>(centroids, std::span<const double>{}, size, domain.bounds);
  const parallel::KdDecomposition& kd = *domain.decomposition;

  const double step = options.step > 0.0 ? options.step : domain.defaultStep;
  const Vec3f extent = domain.bounds.upper - domain.bounds.lower;
  const double coreMargin = 1.01 * step + 1e-5 * static_cast<double>(extent.maxCoeff());
  const double ghostMargin = coreMargin + 1.01 * maxima[0];

  // 4. Send every cell to the ranks whose grown block it overlaps.
  {
    std::vector<std::vector<std::uint32_t>> cellsFor(static_cast<std::size_t>(size));
    std::vector<int> near;
    for (std::size_t c = 0; c < part.mesh.cells.size(); ++c) {
      blocksNear(kd, mesh::cellBounds(part.mesh, part.mesh.cells[c]), ghostMargin, near);
      for (const int b : near) cellsFor[static_cast<std::size_t>(b)].push_back(static_cast<std::uint32_t>(c));
    }
    std::vector<std::uint32_t> stamp(part.mesh.nodeCount(), UINT32_MAX), slot(part.mesh.nodeCount(), 0);
    std::vector<std::vector<std::byte>> outgoing(static_cast<std::size_t>(size));
    for (int b = 0; b < size; ++b)
      if (!cellsFor[static_cast<std::size_t>(b)].empty())
        outgoing[static_cast<std::size_t>(b)] =
            packCells(part, layout, cellsFor[static_cast<std::size_t>(b)], stamp, slot, static_cast<std::uint32_t>(b));
    part = SourcePart{};  // the share is in the buffers now
    const std::vector<std::vector<std::byte>> incoming = comm.alltoall(std::move(outgoing), kTagCells);
    domain.mesh = unpackCells(incoming, layout, byId);
  }

  // 5. Which cells are core and owned, which nodes are trusted.
  const Bounds3f block = kd.boxes()[static_cast<std::size_t>(rank)];
  const Bounds3f core = grown(block, coreMargin);
  domain.trustedNodes.assign(domain.mesh.nodeCount(), 0);
  domain.ownedCells.assign(domain.mesh.cellCount(), 0);
  std::uint64_t owned = 0;
  for (std::size_t c = 0; c < domain.mesh.cells.size(); ++c) {
    const mesh::Hex& h = domain.mesh.cells[c];
    if (overlaps(core, mesh::cellBounds(domain.mesh, h)))
      for (const mesh::NodeId n : h) domain.trustedNodes[n] = 1;
    if (kd.locate(mesh::cellCentroid(domain.mesh, h)) == rank) {
      domain.ownedCells[c] = 1;
      ++owned;
    }
  }
  // Every cell is owned by exactly one rank: the ranks together hold the whole mesh.
  const std::uint64_t ownedTotal = comm.allreduce(owned, ReduceOp::Sum);
  if (ownedTotal != domain.globalCells)
    throw InternalError("domain partition: ranks own " + std::to_string(ownedTotal) + " cells of " +
                        std::to_string(domain.globalCells));
  domain.bytesSent = comm.bytesSent() - sentBefore;
  return domain;
}

}  // namespace vrf::render
