#include "vrf/mesh/spatial_order.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>

#include "vrf/core/error.h"
#include "vrf/core/huge_pages.h"
#include "vrf/core/parallel.h"

namespace vrf::mesh {
namespace {

/// Items per parallel chunk of the gathers and scans: large enough that a chunk's overhead does
/// not show, small enough that two threads share the work evenly.
constexpr std::size_t kGrain = std::size_t{1} << 15;
/// Cells per run sorted alone before the merge rounds.
constexpr std::size_t kSortRun = std::size_t{1} << 16;

/// Spreads the low 21 bits of v so that bit b lands on bit 3b.
std::uint64_t spreadBits(std::uint32_t v) {
  std::uint64_t x = v & 0x1fffffu;
  x = (x | x << 32) & 0x1f00000000ffffull;
  x = (x | x << 16) & 0x1f0000ff0000ffull;
  x = (x | x << 8) & 0x100f00f00f00f00full;
  x = (x | x << 4) & 0x10c30c30c30c30c3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

/// A cell's sort key: its Morton code, then its input number (so that equal codes keep the
/// input's order and the sort has one result whatever the thread count).
struct KeyedCell {
  std::uint64_t key;
  CellId cell;
  bool operator<(const KeyedCell& other) const {
    return key != other.key ? key < other.key : cell < other.cell;
  }
};

/// Sorts `items` in parallel: fixed runs sorted alone, then rounds that merge neighbouring runs.
/// Keys are unique, so the result is the one sorted order.
void parallelSort(std::vector<KeyedCell>& items) {
  const std::size_t n = items.size();
  const std::size_t runs = (n + kSortRun - 1) / kSortRun;
  parallelForChunks(runs, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r < end; ++r)
      std::sort(items.begin() + static_cast<std::ptrdiff_t>(r * kSortRun),
                items.begin() + static_cast<std::ptrdiff_t>(std::min(n, (r + 1) * kSortRun)));
  });
  if (runs <= 1) return;
  std::vector<KeyedCell> buffer;
  resizeInHugePages(buffer, n);
  for (std::size_t width = kSortRun; width < n; width *= 2) {
    const std::size_t pairs = (n + 2 * width - 1) / (2 * width);
    parallelForChunks(pairs, 1, [&](std::size_t begin, std::size_t end) {
      for (std::size_t p = begin; p < end; ++p) {
        const std::size_t lo = p * 2 * width, mid = std::min(n, lo + width), hi = std::min(n, lo + 2 * width);
        std::merge(items.begin() + static_cast<std::ptrdiff_t>(lo), items.begin() + static_cast<std::ptrdiff_t>(mid),
                   items.begin() + static_cast<std::ptrdiff_t>(mid), items.begin() + static_cast<std::ptrdiff_t>(hi),
                   buffer.begin() + static_cast<std::ptrdiff_t>(lo));
      }
    });
    items.swap(buffer);
  }
}

/// out[i] = in[from[i]] per tuple of `components` values (a gather into a new array).
template <class T>
void gatherInPlace(std::vector<T>& values, const std::vector<std::uint32_t>& from, std::size_t components) {
  std::vector<T> out;
  resizeInHugePages(out, values.size());
  parallelForChunks(from.size(), kGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      std::copy_n(values.begin() + static_cast<std::ptrdiff_t>(from[i] * components), components,
                  out.begin() + static_cast<std::ptrdiff_t>(i * components));
  });
  values.swap(out);
}

/// out[to[i]] = in[i] per tuple (the inverse of gatherInPlace with the same map).
template <class T>
void scatterInPlace(std::vector<T>& values, const std::vector<std::uint32_t>& to, std::size_t components) {
  std::vector<T> out;
  resizeInHugePages(out, values.size());
  parallelForChunks(to.size(), kGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      std::copy_n(values.begin() + static_cast<std::ptrdiff_t>(i * components), components,
                  out.begin() + static_cast<std::ptrdiff_t>(to[i] * components));
  });
  values.swap(out);
}

/// Gathers (or scatters) every array of `set`, whose arrays have `tuples` tuples each. An array
/// of another length (which validation would have refused) is a bug of the caller.
void permuteArrays(FieldSet& set, const std::vector<std::uint32_t>& map, bool gather) {
  for (DataArray& a : set.arrays()) {
    if (a.components <= 0 || a.tuples() != map.size() ||
        a.values.size() != map.size() * static_cast<std::size_t>(a.components))
      throw InternalError("spatial order: array '" + a.name + "' does not have one tuple per item");
    if (gather) gatherInPlace(a.values, map, static_cast<std::size_t>(a.components));
    else scatterInPlace(a.values, map, static_cast<std::size_t>(a.components));
  }
}

void checkCounts(const HexMesh& mesh, const SpatialOrder& order) {
  if (order.inputCell.size() != mesh.cellCount() || order.inputNode.size() != mesh.nodeCount())
    throw InternalError("spatial order: computed for " + std::to_string(order.inputCell.size()) + " cells and " +
                        std::to_string(order.inputNode.size()) + " nodes, applied to " +
                        std::to_string(mesh.cellCount()) + " and " + std::to_string(mesh.nodeCount()));
}

/// The cells in Morton order of their centroids, ties by input number.
std::vector<CellId> sortedCells(const HexMesh& mesh) {
  const std::size_t cells = mesh.cellCount();
  const Bounds3f box = mesh.bounds();
  const Vec3d lower = box.lower.cast<double>();
  const double extent = box.empty() ? 0.0 : (box.upper - box.lower).cast<double>().maxCoeff();
  constexpr double kSteps = double(1u << kMortonBitsPerAxis);
  // One step length on all axes: a mesh flat in one direction still gets cube-shaped curve cells.
  const double scale = extent > 0.0 && std::isfinite(extent) ? kSteps / extent : 0.0;
  const auto quantise = [&](double c, int axis) {
    const double q = std::floor((c - lower[axis]) * scale);
    // NaN and values outside the bounds (none in a validated mesh) land on an end of the axis.
    if (!(q > 0.0)) return std::uint32_t{0};
    return q >= kSteps - 1.0 ? (1u << kMortonBitsPerAxis) - 1u : static_cast<std::uint32_t>(q);
  };
  std::vector<KeyedCell> keyed;
  resizeInHugePages(keyed, cells);
  parallelForChunks(cells, kGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) {
      Vec3d centroid = Vec3d::Zero();
      for (NodeId n : mesh.cells[c]) centroid += mesh.points[n].cast<double>();
      centroid /= 8.0;
      keyed[c] = {mortonCode(quantise(centroid.x(), 0), quantise(centroid.y(), 1), quantise(centroid.z(), 2)),
                  static_cast<CellId>(c)};
    }
  });
  parallelSort(keyed);
  std::vector<CellId> order;
  resizeInHugePages(order, cells);
  parallelForChunks(cells, kGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) order[c] = keyed[c].cell;
  });
  return order;
}

/// Nodes in order of first use by the cells in `inputCell` order (corner order within a cell),
/// then the unused ones in input order. Parallel: each node learns the first sorted cell that
/// uses it (an atomic minimum), then a count per chunk of cells gives each chunk its first new
/// node number.
std::vector<NodeId> nodesByFirstUse(const HexMesh& mesh, const std::vector<CellId>& inputCell) {
  const std::size_t nodes = mesh.nodeCount(), cells = inputCell.size();
  std::vector<CellId> firstCell;
  resizeInHugePages(firstCell, nodes);
  std::fill(firstCell.begin(), firstCell.end(), std::numeric_limits<CellId>::max());
  parallelForChunks(cells, kGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c)
      for (NodeId n : mesh.cells[inputCell[c]]) {
        std::atomic_ref<CellId> first(firstCell[n]);
        CellId seen = first.load(std::memory_order_relaxed);
        while (c < seen && !first.compare_exchange_weak(seen, static_cast<CellId>(c), std::memory_order_relaxed)) {
        }
      }
  });
  // Corner k of sorted cell c introduces its node when c is the node's first cell and no earlier
  // corner of c holds the same node (a collapsed cell repeats nodes).
  const auto introduces = [&](std::size_t c, int k) {
    const Hex& hex = mesh.cells[inputCell[c]];
    if (firstCell[hex[static_cast<std::size_t>(k)]] != c) return false;
    for (int j = 0; j < k; ++j)
      if (hex[static_cast<std::size_t>(j)] == hex[static_cast<std::size_t>(k)]) return false;
    return true;
  };
  const std::size_t chunks = (cells + kGrain - 1) / kGrain;
  std::vector<std::size_t> firstOfChunk(chunks + 1, 0);
  parallelForChunks(cells, kGrain, [&](std::size_t begin, std::size_t end) {
    std::size_t count = 0;
    for (std::size_t c = begin; c < end; ++c)
      for (int k = 0; k < 8; ++k) count += introduces(c, k) ? 1 : 0;
    firstOfChunk[begin / kGrain + 1] = count;
  });
  for (std::size_t i = 0; i < chunks; ++i) firstOfChunk[i + 1] += firstOfChunk[i];
  std::vector<NodeId> inputNode;
  resizeInHugePages(inputNode, nodes);
  parallelForChunks(cells, kGrain, [&](std::size_t begin, std::size_t end) {
    std::size_t next = firstOfChunk[begin / kGrain];
    for (std::size_t c = begin; c < end; ++c)
      for (int k = 0; k < 8; ++k)
        if (introduces(c, k)) inputNode[next++] = mesh.cells[inputCell[c]][static_cast<std::size_t>(k)];
  });
  std::size_t next = firstOfChunk[chunks];
  for (std::size_t n = 0; n < nodes; ++n)
    if (firstCell[n] == std::numeric_limits<CellId>::max()) inputNode[next++] = static_cast<NodeId>(n);
  if (next != nodes) throw InternalError("spatial order: node renumbering lost nodes");
  return inputNode;
}

}  // namespace

std::uint64_t mortonCode(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return spreadBits(x) | spreadBits(y) << 1 | spreadBits(z) << 2;
}

SpatialOrder computeSpatialOrder(const HexMesh& mesh) {
  SpatialOrder order;
  order.inputCell = sortedCells(mesh);
  order.inputNode = nodesByFirstUse(mesh, order.inputCell);
  return order;
}

void applySpatialOrder(HexMesh& mesh, const SpatialOrder& order) {
  checkCounts(mesh, order);
  {
    // The cells first, while the node map (old -> new) exists; then it goes before the node arrays.
    std::vector<NodeId> newNode;
    resizeInHugePages(newNode, mesh.nodeCount());
    parallelForChunks(newNode.size(), kGrain, [&](std::size_t begin, std::size_t end) {
      for (std::size_t n = begin; n < end; ++n) newNode[order.inputNode[n]] = static_cast<NodeId>(n);
    });
    std::vector<Hex> cells;
    resizeInHugePages(cells, mesh.cellCount());
    parallelForChunks(cells.size(), kGrain, [&](std::size_t begin, std::size_t end) {
      for (std::size_t c = begin; c < end; ++c) {
        const Hex& in = mesh.cells[order.inputCell[c]];
        for (std::size_t k = 0; k < 8; ++k) cells[c][k] = newNode[in[k]];
      }
    });
    mesh.cells.swap(cells);
  }
  gatherInPlace(mesh.points, order.inputNode, 1);
  if (!mesh.globalNodeIds.empty()) {
    if (mesh.globalNodeIds.size() != mesh.nodeCount())
      throw InternalError("spatial order: global node ids do not have one entry per node");
    gatherInPlace(mesh.globalNodeIds, order.inputNode, 1);
  }
  permuteArrays(mesh.pointData, order.inputNode, true);
  permuteArrays(mesh.cellData, order.inputCell, true);
}

void restoreInputOrder(HexMesh& mesh, const SpatialOrder& order) {
  checkCounts(mesh, order);
  {
    std::vector<Hex> cells;
    resizeInHugePages(cells, mesh.cellCount());
    parallelForChunks(cells.size(), kGrain, [&](std::size_t begin, std::size_t end) {
      for (std::size_t c = begin; c < end; ++c) {
        Hex& out = cells[order.inputCell[c]];
        for (std::size_t k = 0; k < 8; ++k) out[k] = order.inputNode[mesh.cells[c][k]];
      }
    });
    mesh.cells.swap(cells);
  }
  scatterInPlace(mesh.points, order.inputNode, 1);
  if (!mesh.globalNodeIds.empty()) scatterInPlace(mesh.globalNodeIds, order.inputNode, 1);
  permuteArrays(mesh.pointData, order.inputNode, false);
  permuteArrays(mesh.cellData, order.inputCell, false);
}

void applyNodeOrder(FieldSet& pointData, const SpatialOrder& order) { permuteArrays(pointData, order.inputNode, true); }
void applyCellOrder(FieldSet& cellData, const SpatialOrder& order) { permuteArrays(cellData, order.inputCell, true); }

SpatialOrder composeOrders(const SpatialOrder& first, const SpatialOrder& second) {
  if (first.inputCell.size() != second.inputCell.size() || first.inputNode.size() != second.inputNode.size())
    throw InternalError("spatial order: composing orders of different meshes");
  SpatialOrder both;
  both.inputCell.reserve(first.inputCell.size());
  both.inputNode.reserve(first.inputNode.size());
  for (CellId c : second.inputCell) both.inputCell.push_back(first.inputCell[c]);
  for (NodeId n : second.inputNode) both.inputNode.push_back(first.inputNode[n]);
  return both;
}

std::string withInputCellNumbers(std::string_view message, const SpatialOrder& order) {
  constexpr std::string_view kWord = "cell ";
  std::string out;
  std::size_t pos = 0;
  while (pos < message.size()) {
    const std::size_t hit = message.find(kWord, pos);
    if (hit == std::string_view::npos) break;
    const std::size_t digits = hit + kWord.size();
    std::uint64_t number = 0;
    const auto [end, error] = std::from_chars(message.data() + digits, message.data() + message.size(), number);
    out.append(message.substr(pos, digits - pos));
    const std::size_t after = static_cast<std::size_t>(end - message.data());
    // Only a whole word ("cell" not ending another word) followed by a number of a reordered cell.
    const bool word = hit == 0 || !std::isalnum(static_cast<unsigned char>(message[hit - 1]));
    if (error == std::errc{} && after > digits && word && number < order.inputCell.size()) {
      out.append(std::to_string(order.inputCell[number]));
      pos = after;
    } else {
      pos = digits;
    }
  }
  out.append(message.substr(std::min(pos, message.size())));
  return out;
}

}  // namespace vrf::mesh
