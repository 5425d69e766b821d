#include "vrf/io/structured_grid.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "number_list.h"
#include "vrf/core/error.h"

namespace vrf::io {
namespace {

/// What the pieces say about one cell of the whole extent.
enum CellState : std::uint8_t {
  kAbsent = 0,  ///< No piece holds it (yet), or only as a duplicate of another piece's cell.
  kOwned = 1,   ///< A piece holds it; its cell data is copied.
  kHidden = 2,  ///< Blanked (HIDDENCELL): skipped whatever other pieces say.
};

/// Extents beyond this are refused: it keeps every index sum and product far from overflow.
constexpr std::int64_t kMaxExtentIndex = std::int64_t{1} << 62;

/// VTK_HEXAHEDRON node c of cell (i, j, k) in a right-handed grid sits at grid node
/// (i, j, k) + kHexCorner[c]; in a left-handed one at the corner mirrored in i.
constexpr std::array<int, 8> kMirrorInI{1, 0, 3, 2, 5, 4, 7, 6};

std::uint64_t product(const std::array<std::uint64_t, 3>& n) { return n[0] * n[1] * n[2]; }

std::array<std::uint64_t, 3> cellDims(const GridExtent& extent) {
  const std::array<std::uint64_t, 3> n = extent.nodeDims();
  return {n[0] - 1, n[1] - 1, n[2] - 1};
}

const char* axisName(std::size_t axis) { return axis == 0 ? "i" : axis == 1 ? "j" : "k"; }

/// Copies the tuples of `from` (laid out on `extent`, nodes or cells) into `to`, laid out on the
/// whole grid of `wholeDims` starting at `wholeLo`.
void copyBox(const mesh::DataArray& from, mesh::DataArray& to, const std::array<std::uint64_t, 3>& pieceDims,
             const std::array<std::uint64_t, 3>& offset, const std::array<std::uint64_t, 3>& wholeDims) {
  const auto components = static_cast<std::size_t>(from.components);
  std::size_t source = 0;
  for (std::uint64_t k = 0; k < pieceDims[2]; ++k)
    for (std::uint64_t j = 0; j < pieceDims[1]; ++j) {
      const std::uint64_t row = ((offset[2] + k) * wholeDims[1] + offset[1] + j) * wholeDims[0] + offset[0];
      const std::size_t values = static_cast<std::size_t>(pieceDims[0]) * components;
      std::copy_n(from.values.begin() + static_cast<std::ptrdiff_t>(source), values,
                  to.values.begin() + static_cast<std::ptrdiff_t>(row * components));
      source += values;
    }
}

/// Checks that `fields` matches `reference` in names and components, and holds `tuples` tuples.
void checkFields(const mesh::FieldSet& fields, const mesh::FieldSet& reference, std::uint64_t tuples,
                 const char* what, const std::string& source, const std::string& place) {
  for (const mesh::DataArray& array : fields.arrays()) {
    if (array.values.size() != tuples * static_cast<std::uint64_t>(array.components))
      throwInputError(source, place,
                      std::string(what) + " array \"" + array.name + "\" holds " + std::to_string(array.tuples()) +
                          " tuples, expected " + std::to_string(tuples));
    const mesh::DataArray* match = reference.find(array.name);
    if (!match || match->components != array.components)
      throwInputError(source, place,
                      std::string(what) + " array \"" + array.name + "\" (" + std::to_string(array.components) +
                          " components) does not match the first piece's arrays");
  }
  if (fields.size() != reference.size())
    throwInputError(source, place, std::string(what) + " holds " + std::to_string(fields.size()) +
                                       " arrays, the first piece " + std::to_string(reference.size()));
}

std::uint64_t fieldBytesPerTuple(const mesh::FieldSet& fields) {
  std::uint64_t bytes = 0;
  for (const mesh::DataArray& array : fields.arrays()) bytes += static_cast<std::uint64_t>(array.components) * sizeof(float);
  return bytes;
}

/// The sign of the Jacobian at the centre of the cell whose nodes (in VTK_HEXAHEDRON order for a
/// right-handed grid) are `x`: +1, -1, or 0 for a flat cell.
int centreOrientation(const std::array<Vec3d, 8>& x) {
  const Vec3d alongI = (x[1] - x[0]) + (x[2] - x[3]) + (x[5] - x[4]) + (x[6] - x[7]);
  const Vec3d alongJ = (x[3] - x[0]) + (x[2] - x[1]) + (x[7] - x[4]) + (x[6] - x[5]);
  const Vec3d alongK = (x[4] - x[0]) + (x[5] - x[1]) + (x[6] - x[2]) + (x[7] - x[3]);
  const double volume = alongI.dot(alongJ.cross(alongK));
  return volume > 0.0 ? 1 : volume < 0.0 ? -1 : 0;
}

}  // namespace

std::array<std::uint64_t, 3> GridExtent::nodeDims() const {
  return {static_cast<std::uint64_t>(hi[0] - lo[0]) + 1, static_cast<std::uint64_t>(hi[1] - lo[1]) + 1,
          static_cast<std::uint64_t>(hi[2] - lo[2]) + 1};
}

bool GridExtent::contains(const GridExtent& inner) const {
  for (std::size_t a = 0; a < 3; ++a)
    if (inner.lo[a] < lo[a] || inner.hi[a] > hi[a]) return false;
  return true;
}

GridExtent parseGridExtent(std::string_view text, const std::string& source, const std::string& place) {
  const std::optional<std::vector<std::int64_t>> values = parseNumberList<std::int64_t>(text, 6);
  if (!values || std::any_of(values->begin(), values->end(),
                             [](std::int64_t v) { return v > kMaxExtentIndex || v < -kMaxExtentIndex; }))
    throwInputError(source, place, "extent \"" + std::string(text.substr(0, 80)) + "\" is not six integers");
  GridExtent extent;
  for (std::size_t a = 0; a < 3; ++a) {
    extent.lo[a] = (*values)[2 * a];
    extent.hi[a] = (*values)[2 * a + 1];
    if (extent.hi[a] < extent.lo[a])
      throwInputError(source, place, "extent \"" + std::string(text) + "\" ends before it starts along " + axisName(a));
  }
  return extent;
}

std::uint64_t checkGridDimensions(const std::array<std::uint64_t, 3>& nodeDims, const std::string& source,
                                  const std::string& place) {
  for (std::size_t a = 0; a < 3; ++a)
    if (nodeDims[a] < 2)
      throwInputError(source, place,
                      "the grid is " + std::to_string(nodeDims[0]) + " x " + std::to_string(nodeDims[1]) + " x " +
                          std::to_string(nodeDims[2]) + " nodes: with " + std::to_string(nodeDims[a]) +
                          " node along " + axisName(a) +
                          " it has no hexahedra (vrf renders 3-D grids only)");
  const std::uint64_t nodes = saturatingProduct(nodeDims[0], nodeDims[1], nodeDims[2]);
  if (nodes > mesh::kMaxNodes)
    throwInputError(source, place,
                    "the grid's " + std::to_string(nodeDims[0]) + " x " + std::to_string(nodeDims[1]) + " x " +
                        std::to_string(nodeDims[2]) + " nodes exceed the 32-bit limit of " +
                        std::to_string(mesh::kMaxNodes) + "; split it into pieces");
  // Fewer cells than nodes: the cell count is within the limit too.
  return nodes;
}

std::vector<std::uint8_t> takeGhostArray(mesh::FieldSet& fields, const std::string& source, const std::string& place) {
  const mesh::DataArray* ghost = fields.find(kGhostArrayName);
  if (!ghost) return {};
  if (ghost->components != 1)
    throwInputError(source, place, std::string(kGhostArrayName) + " has " + std::to_string(ghost->components) +
                                       " components, expected 1 (one flag byte per point or cell)");
  std::vector<std::uint8_t> flags(ghost->values.size());
  for (std::size_t i = 0; i < flags.size(); ++i) {
    const float value = ghost->values[i];
    if (!(value >= 0.0f && value <= 255.0f) || value != std::floor(value))
      throwInputError(source, place, std::string(kGhostArrayName) + " value " + std::to_string(i) +
                                         " is not a flag byte (an integer in [0, 255])");
    flags[i] = static_cast<std::uint8_t>(value);
  }
  fields.remove(kGhostArrayName);
  return flags;
}

StructuredAssembly::StructuredAssembly(GridExtent whole, std::string source, MemoryEstimate& memory)
    : whole_(whole), dims_(whole.nodeDims()), source_(std::move(source)), memory_(memory) {}

std::uint64_t StructuredAssembly::nodeIndex(std::int64_t i, std::int64_t j, std::int64_t k) const {
  return (static_cast<std::uint64_t>(k) * dims_[1] + static_cast<std::uint64_t>(j)) * dims_[0] +
         static_cast<std::uint64_t>(i);
}

std::uint64_t StructuredAssembly::cellIndex(std::int64_t i, std::int64_t j, std::int64_t k) const {
  return (static_cast<std::uint64_t>(k) * (dims_[1] - 1) + static_cast<std::uint64_t>(j)) * (dims_[0] - 1) +
         static_cast<std::uint64_t>(i);
}

void StructuredAssembly::allocate(const StructuredPiece& shape) {
  const std::uint64_t nodes = product(dims_);
  const std::uint64_t cells = product(cellDims(whole_));
  memory_.add(saturatingProduct(nodes, sizeof(Vec3f) + 1 + fieldBytesPerTuple(shape.pointData)), "",
              "the grid's points and point data");
  memory_.add(saturatingProduct(cells, 1 + fieldBytesPerTuple(shape.cellData)), "", "the grid's cell data");
  points_.assign(static_cast<std::size_t>(nodes), Vec3f::Zero());
  pointHidden_.assign(static_cast<std::size_t>(nodes), 0);
  cellState_.assign(static_cast<std::size_t>(cells), kAbsent);
  const auto empty = [](const mesh::FieldSet& from, std::uint64_t tuples) {
    mesh::FieldSet out;
    for (const mesh::DataArray& array : from.arrays()) {
      mesh::DataArray copy;
      copy.name = array.name;
      copy.components = array.components;
      copy.sourceType = array.sourceType;
      copy.values.assign(static_cast<std::size_t>(tuples) * static_cast<std::size_t>(array.components), 0.0f);
      out.add(std::move(copy));
    }
    return out;
  };
  pointData_ = empty(shape.pointData, nodes);
  cellData_ = empty(shape.cellData, cells);
}

void StructuredAssembly::add(StructuredPiece piece, const std::string& place, bool alreadyCharged) {
  const GridExtent& extent = piece.extent;
  const auto describe = [](const GridExtent& e) {
    std::string text;
    for (std::size_t a = 0; a < 3; ++a) {
      if (a) text += ' ';
      text += std::to_string(e.lo[a]);
      text += ' ';
      text += std::to_string(e.hi[a]);
    }
    return text;
  };
  if (!whole_.contains(extent))
    throwInputError(source_, place, "extent \"" + describe(extent) + "\" leaves the whole extent \"" + describe(whole_) + "\"");
  for (std::size_t a = 0; a < 3; ++a)
    if (extent.hi[a] == extent.lo[a])
      throwInputError(source_, place, "extent \"" + describe(extent) + "\" is flat along " + axisName(a) +
                                          ": a piece must hold hexahedra");
  const std::array<std::uint64_t, 3> nodeDims = extent.nodeDims();
  const std::array<std::uint64_t, 3> pieceCells = cellDims(extent);
  const std::uint64_t nodes = product(nodeDims);
  const std::uint64_t cells = product(pieceCells);
  if (piece.points.size() != nodes)
    throwInputError(source_, place, "holds " + std::to_string(piece.points.size()) + " points, its extent " +
                                        std::to_string(nodes));
  if (!piece.pointGhost.empty() && piece.pointGhost.size() != nodes)
    throwInputError(source_, place, std::string(kGhostArrayName) + " of the points holds " +
                                        std::to_string(piece.pointGhost.size()) + " values, expected " + std::to_string(nodes));
  if (!piece.cellGhost.empty() && piece.cellGhost.size() != cells)
    throwInputError(source_, place, std::string(kGhostArrayName) + " of the cells holds " +
                                        std::to_string(piece.cellGhost.size()) + " values, expected " + std::to_string(cells));
  checkFields(piece.pointData, started_ ? pointData_ : piece.pointData, nodes, "point", source_, place);
  checkFields(piece.cellData, started_ ? cellData_ : piece.cellData, cells, "cell", source_, place);

  if (!started_ && extent == whole_) {
    // The usual one-piece grid: its buffers become the grid's, nothing is copied.
    if (!alreadyCharged)
      memory_.add(saturatingProduct(nodes, sizeof(Vec3f) + fieldBytesPerTuple(piece.pointData)) +
                      saturatingProduct(cells, fieldBytesPerTuple(piece.cellData)),
                  place, "the piece");
    memory_.add(nodes + cells, place, "the grid's blanking flags");
    points_ = std::move(piece.points);
    pointData_ = std::move(piece.pointData);
    cellData_ = std::move(piece.cellData);
    pointHidden_.assign(static_cast<std::size_t>(nodes), 0);
    cellState_.assign(static_cast<std::size_t>(cells), kOwned);
    for (std::size_t n = 0; n < piece.pointGhost.size(); ++n)
      if (piece.pointGhost[n] & kHiddenPoint) pointHidden_[n] = 1;
    for (std::size_t c = 0; c < piece.cellGhost.size(); ++c) {
      if (piece.cellGhost[c] & kHiddenCell) cellState_[c] = kHidden;
      else if (piece.cellGhost[c] & kDuplicateCell) cellState_[c] = kAbsent;
    }
    started_ = true;
    return;
  }
  if (!started_) allocate(piece);
  started_ = true;
  const std::array<std::uint64_t, 3> offset{static_cast<std::uint64_t>(extent.lo[0] - whole_.lo[0]),
                                            static_cast<std::uint64_t>(extent.lo[1] - whole_.lo[1]),
                                            static_cast<std::uint64_t>(extent.lo[2] - whole_.lo[2])};
  // Nodes: shared face nodes are written by each piece holding them (the same values).
  std::size_t n = 0;
  for (std::uint64_t k = 0; k < nodeDims[2]; ++k)
    for (std::uint64_t j = 0; j < nodeDims[1]; ++j)
      for (std::uint64_t i = 0; i < nodeDims[0]; ++i, ++n) {
        const std::uint64_t global = ((offset[2] + k) * dims_[1] + offset[1] + j) * dims_[0] + offset[0] + i;
        points_[global] = piece.points[n];
        if (!piece.pointGhost.empty() && (piece.pointGhost[n] & kHiddenPoint)) pointHidden_[global] = 1;
      }
  for (const mesh::DataArray& array : piece.pointData.arrays())
    copyBox(array, *pointData_.find(array.name), nodeDims, offset, dims_);
  const std::array<std::uint64_t, 3> wholeCells = cellDims(whole_);
  // Cells: a duplicate is left to its owner; an owned cell's data is copied, once.
  std::size_t c = 0;
  for (std::uint64_t k = 0; k < pieceCells[2]; ++k)
    for (std::uint64_t j = 0; j < pieceCells[1]; ++j)
      for (std::uint64_t i = 0; i < pieceCells[0]; ++i, ++c) {
        const std::uint64_t global = ((offset[2] + k) * wholeCells[1] + offset[1] + j) * wholeCells[0] + offset[0] + i;
        const std::uint8_t flags = piece.cellGhost.empty() ? 0 : piece.cellGhost[c];
        if (flags & kHiddenCell) {
          cellState_[global] = kHidden;
          continue;
        }
        if ((flags & kDuplicateCell) || cellState_[global] != kAbsent) continue;
        cellState_[global] = kOwned;
        for (const mesh::DataArray& array : piece.cellData.arrays()) {
          mesh::DataArray& target = *cellData_.find(array.name);
          const auto components = static_cast<std::size_t>(array.components);
          std::copy_n(array.values.begin() + static_cast<std::ptrdiff_t>(c * components), components,
                      target.values.begin() + static_cast<std::ptrdiff_t>(global * components));
        }
      }
}

mesh::HexMesh StructuredAssembly::finish() {
  if (!started_) throwInputError(source_, "", "the grid has no pieces");
  const std::array<std::uint64_t, 3> cells = cellDims(whole_);
  const std::uint64_t nodeCount = product(dims_);
  const auto ni = static_cast<std::int64_t>(cells[0]);
  const auto nj = static_cast<std::int64_t>(cells[1]);
  const auto nk = static_cast<std::int64_t>(cells[2]);
  const auto natural = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    std::array<std::uint64_t, 8> nodes;
    for (std::size_t c = 0; c < 8; ++c)
      nodes[c] = nodeIndex(i + mesh::kHexCorner[c][0], j + mesh::kHexCorner[c][1], k + mesh::kHexCorner[c][2]);
    return nodes;
  };
  // Which cells stay, and the grid's handedness: the majority of the kept cells' orientations
  // (a grid is right- or left-handed as a whole; a folded cell stays inverted for validation).
  std::uint64_t kept = 0;
  std::int64_t orientation = 0;
  for (std::int64_t k = 0; k < nk; ++k)
    for (std::int64_t j = 0; j < nj; ++j)
      for (std::int64_t i = 0; i < ni; ++i) {
        std::uint8_t& state = cellState_[cellIndex(i, j, k)];
        if (state != kOwned) continue;
        const std::array<std::uint64_t, 8> nodes = natural(i, j, k);
        std::array<Vec3d, 8> x;
        bool hidden = false;
        for (std::size_t c = 0; c < 8; ++c) {
          hidden = hidden || pointHidden_[nodes[c]] != 0;
          x[c] = points_[nodes[c]].cast<double>();
        }
        if (hidden) {
          state = kHidden;
          continue;
        }
        ++kept;
        orientation += centreOrientation(x);
      }
  const bool mirrored = orientation < 0;

  // Node numbering: the nodes of kept cells, in grid order.
  constexpr auto kUnused = std::numeric_limits<mesh::NodeId>::max();
  memory_.add(saturatingProduct(nodeCount, sizeof(mesh::NodeId)), "", "numbering the grid's nodes");
  std::vector<mesh::NodeId> newId(static_cast<std::size_t>(nodeCount), kUnused);
  for (std::int64_t k = 0; k < nk; ++k)
    for (std::int64_t j = 0; j < nj; ++j)
      for (std::int64_t i = 0; i < ni; ++i)
        if (cellState_[cellIndex(i, j, k)] == kOwned)
          for (const std::uint64_t node : natural(i, j, k)) newId[node] = 0;
  mesh::NodeId used = 0;
  for (mesh::NodeId& id : newId)
    if (id == 0) id = used++;

  mesh::HexMesh mesh;
  const bool allNodes = used == nodeCount;
  const bool allCells = kept == cellState_.size();
  memory_.add(saturatingProduct(kept, sizeof(mesh::Hex)), "", "the grid's hexahedra");
  if (!allNodes)
    memory_.add(saturatingProduct(used, sizeof(Vec3f) + fieldBytesPerTuple(pointData_)), "", "the kept nodes");
  if (!allCells) memory_.add(saturatingProduct(kept, fieldBytesPerTuple(cellData_)), "", "the kept cells' data");
  mesh.cells.reserve(static_cast<std::size_t>(kept));
  std::vector<std::size_t> keptCells;
  if (!allCells) keptCells.reserve(static_cast<std::size_t>(kept));
  for (std::int64_t k = 0; k < nk; ++k)
    for (std::int64_t j = 0; j < nj; ++j)
      for (std::int64_t i = 0; i < ni; ++i) {
        const std::uint64_t cell = cellIndex(i, j, k);
        if (cellState_[cell] != kOwned) continue;
        const std::array<std::uint64_t, 8> nodes = natural(i, j, k);
        mesh::Hex hex;
        for (std::size_t c = 0; c < 8; ++c)
          hex[c] = newId[nodes[mirrored ? static_cast<std::size_t>(kMirrorInI[c]) : c]];
        mesh.cells.push_back(hex);
        if (!allCells) keptCells.push_back(static_cast<std::size_t>(cell));
      }

  if (allNodes) {
    mesh.points = std::move(points_);
    mesh.pointData = std::move(pointData_);
  } else {
    mesh.points.resize(used);
    for (std::size_t n = 0; n < newId.size(); ++n)
      if (newId[n] != kUnused) mesh.points[newId[n]] = points_[n];
    for (const mesh::DataArray& array : pointData_.arrays()) {
      mesh::DataArray out{array.name, array.components, {}, array.sourceType};
      const auto components = static_cast<std::size_t>(array.components);
      out.values.resize(used * components);
      for (std::size_t n = 0; n < newId.size(); ++n)
        if (newId[n] != kUnused)
          std::copy_n(array.values.begin() + static_cast<std::ptrdiff_t>(n * components), components,
                      out.values.begin() + static_cast<std::ptrdiff_t>(newId[n] * components));
      mesh.pointData.add(std::move(out));
    }
  }
  if (allCells) {
    mesh.cellData = std::move(cellData_);
  } else {
    for (const mesh::DataArray& array : cellData_.arrays()) {
      mesh::DataArray out{array.name, array.components, {}, array.sourceType};
      const auto components = static_cast<std::size_t>(array.components);
      out.values.resize(keptCells.size() * components);
      for (std::size_t c = 0; c < keptCells.size(); ++c)
        std::copy_n(array.values.begin() + static_cast<std::ptrdiff_t>(keptCells[c] * components), components,
                    out.values.begin() + static_cast<std::ptrdiff_t>(c * components));
      mesh.cellData.add(std::move(out));
    }
  }
  return mesh;
}

}  // namespace vrf::io
