#include "vrf/io/vtu_reader.h"

#include <atomic>
#include <cstdint>
#include <cstring>
#include <pugixml.hpp>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "base64.h"
#include "vrf/core/error.h"
#include "vrf/core/parallel_first_touch.h"
#include "vrf/core/scalar_type.h"
#include "vrf/io/pvtu_reader.h"
#include "vrf/mesh/mesh_builder.h"
#include "vrf/mesh/vtk_cell_type.h"
#include "vtk_xml_file.h"

namespace vrf::io {
namespace {

using detail::DecodeError;
using xml::Expected;
using xml::RawArray;

/// Calls f(T{}) with the C++ integer type that `type` names (the caller has excluded the
/// floating types).
constexpr std::uint64_t kHexNodes = 8;
constexpr int kHexahedron = static_cast<int>(mesh::VtkCellType::Hexahedron);

/// value >= 0, without a comparison an unsigned type makes pointless (-Wtype-limits).
template <class T>
bool nonNegative(T value) {
  if constexpr (std::is_signed_v<T>)
    return value >= 0;
  else
    return true;
}

template <class F>
void visitIntegerType(ScalarType type, F&& f) {
  switch (type) {
    case ScalarType::Int8:
      return f(std::int8_t{});
    case ScalarType::UInt8:
      return f(std::uint8_t{});
    case ScalarType::Int16:
      return f(std::int16_t{});
    case ScalarType::UInt16:
      return f(std::uint16_t{});
    case ScalarType::Int32:
      return f(std::int32_t{});
    case ScalarType::UInt32:
      return f(std::uint32_t{});
    case ScalarType::Int64:
      return f(std::int64_t{});
    case ScalarType::UInt64:
      return f(std::uint64_t{});
    case ScalarType::Float32:
    case ScalarType::Float64:
      return;
  }
}

/// A .vtu: the shared VTK XML decoding plus the cells and fields of UnstructuredGrid pieces.
class VtuParser : private xml::VtkXmlFile {
 public:
  VtuParser(std::string_view bytes, const std::string& source, std::uint64_t memoryBudgetBytes,
            const MappedFile* mapping)
      : VtkXmlFile(bytes, source, memoryBudgetBytes) {
    setMapping(mapping);
  }

  mesh::HexMesh parse() {
    const pugi::xml_node root = loadDocument();
    readFileType(root);
    readEncodingAttributes(root);
    const pugi::xml_node grid = root.child("UnstructuredGrid");
    if (!grid) throwInputError(source_, placeOf(root), "no <UnstructuredGrid> element");
    std::vector<pugi::xml_node> pieceNodes;
    for (pugi::xml_node piece : grid.children("Piece")) pieceNodes.push_back(piece);
    if (pieceNodes.empty()) throwInputError(source_, placeOf(grid), "no <Piece> element");
    multiPiece_ = pieceNodes.size() > 1;
    std::vector<mesh::HexMesh> pieces;
    for (std::size_t i = 0; i < pieceNodes.size(); ++i) {
      pieceIndex_ = i;
      pieces.push_back(readPiece(pieceNodes[i]));
    }
    if (pieces.size() == 1) return std::move(pieces.front());
    // Merging copies what the pieces hold.
    std::uint64_t held = 0;
    for (const mesh::HexMesh& piece : pieces) held += piece.memoryBytes();
    memory_.add(held, "UnstructuredGrid", "merging the pieces");
    return mergePieces(std::move(pieces), source_);
  }

 private:
  void readFileType(pugi::xml_node root) const {
    const std::string_view type = root.attribute("type").value();
    if (type == "PUnstructuredGrid") fail(root, "type is PUnstructuredGrid: this is a .pvtu, read it as one");
    if (type != "UnstructuredGrid")
      fail(root, "type '" + std::string(type) + "' is not supported (expected UnstructuredGrid)");
  }

  mesh::HexMesh readPiece(pugi::xml_node piece) {
    const std::uint64_t pointCount = countAttribute(piece, "NumberOfPoints");
    const std::uint64_t cellCount = countAttribute(piece, "NumberOfCells");
    if (pointCount > mesh::kMaxNodes)
      fail(piece, "NumberOfPoints " + std::to_string(pointCount) + " exceeds the 32-bit limit of " +
                      std::to_string(mesh::kMaxNodes) + "; split the mesh into pieces (.pvtu)");
    if (cellCount > mesh::kMaxCells)
      fail(piece, "NumberOfCells " + std::to_string(cellCount) + " exceeds the 32-bit limit of " +
                      std::to_string(mesh::kMaxCells) + "; split the mesh into pieces (.pvtu)");
    mesh::MeshBuilder builder(source_);
    builder.setPoints(readPoints(piece, pointCount));
    readCells(piece, pointCount, cellCount, builder);
    readFields(piece.child("PointData"), {pointCount, "NumberOfPoints"}, true, builder.pointData(),
               &builder.globalNodeIds());
    // VTK names the array of VTK_LAGRANGE_HEXAHEDRON orders in this attribute.
    if (const pugi::xml_attribute degrees = piece.child("CellData").attribute("HigherOrderDegrees"))
      builder.setHigherOrderDegreesArray(degrees.value());
    readFields(piece.child("CellData"), {cellCount, "NumberOfCells"}, false, builder.cellData(), nullptr);
    mesh::HexMesh mesh = builder.finish();
    mesh.skippedArrays = takeSkippedArrays();
    return mesh;
  }

  std::vector<Vec3f> readPoints(pugi::xml_node piece, std::uint64_t pointCount) const {
    const pugi::xml_node points = piece.child("Points");
    if (!points) {
      if (pointCount == 0) return {};
      fail(piece, "missing <Points>");
    }
    const pugi::xml_node node = points.child("DataArray");
    if (!node) fail(points, "missing DataArray");
    // Held: the floats, then the Vec3f points built from them.
    const xml::ArrayLayout layout = arrayLayout(node);
    if (layout.components != 3) {
      // Decoded first all the same: a defect in the data is reported before the components.
      readArray(node, {pointCount, "NumberOfPoints"}, 2 * sizeof(float));
      fail(node, "NumberOfComponents must be 3, not " + std::to_string(layout.components));
    }
    static_assert(sizeof(Vec3f) == 3 * sizeof(float), "points are decoded as consecutive floats");
    std::vector<Vec3f> result;
    readFloats(node, layout, {pointCount, "NumberOfPoints"}, 2 * sizeof(float), [&](std::size_t values) {
      resizeInHugePagesTouchedInParallel(result, values / 3);
      return result.empty() ? nullptr : result.front().data();
    });
    return result;
  }

  void readCells(pugi::xml_node piece, std::uint64_t pointCount, std::uint64_t cellCount,
                 mesh::MeshBuilder& builder) const {
    const pugi::xml_node cells = piece.child("Cells");
    if (!cells) {
      if (cellCount == 0) return;
      fail(piece, "missing <Cells>");
    }
    if (readRegularHexahedra(cells, pointCount, cellCount, builder)) return;
    // faces/faceoffsets only describe VTK_POLYHEDRON cells, which the builder rejects anyway.
    const pugi::xml_node offsetsNode = namedArray(cells, "offsets");
    const std::vector<std::int64_t> offsets = readIntegers(offsetsNode, {cellCount, "NumberOfCells"});
    std::int64_t previous = 0;
    for (std::size_t cell = 0; cell < offsets.size(); ++cell) {
      if (offsets[cell] < previous)
        fail(offsetsNode, "offsets must not decrease: cell " + std::to_string(cell) + " ends at " +
                              std::to_string(offsets[cell]) + " after " + std::to_string(previous));
      previous = offsets[cell];
    }
    const pugi::xml_node typesNode = namedArray(cells, "types");
    const std::vector<std::int64_t> types = readIntegers(typesNode, {cellCount, "NumberOfCells"});
    const pugi::xml_node connectivityNode = namedArray(cells, "connectivity");
    const std::vector<std::int64_t> connectivity =
        readIntegers(connectivityNode, {static_cast<std::uint64_t>(previous), "the last offset"});
    for (std::size_t i = 0; i < connectivity.size(); ++i)
      if (connectivity[i] < 0 || static_cast<std::uint64_t>(connectivity[i]) >= pointCount)
        fail(connectivityNode, "node id " + std::to_string(connectivity[i]) + " at index " + std::to_string(i) +
                                   " is out of range [0, " + std::to_string(pointCount) + ")");
    builder.reserveCells(cellCount);
    std::int64_t begin = 0;
    for (std::size_t cell = 0; cell < offsets.size(); ++cell) {
      if (types[cell] < 0 || types[cell] > 255)
        fail(typesNode, "cell " + std::to_string(cell) + " has invalid type code " + std::to_string(types[cell]));
      const std::span<const std::int64_t> nodes(connectivity.data() + begin,
                                                static_cast<std::size_t>(offsets[cell] - begin));
      builder.addCell(cell, static_cast<int>(types[cell]), nodes);
      begin = offsets[cell];
    }
  }

  /// The cells of the usual large file, every one a VTK_HEXAHEDRON with offsets 8, 16, 24, ...:
  /// decoded in parallel straight into the mesh's cells (node ids checked on the way), without
  /// the int64 copies of the arrays. Returns false, having kept nothing and charged nothing,
  /// for any other file or on any defect: readCells then decodes the arrays as always and
  /// reports the first problem, so messages do not depend on this path.
  bool readRegularHexahedra(pugi::xml_node cells, std::uint64_t pointCount, std::uint64_t cellCount,
                            mesh::MeshBuilder& builder) const {
    const auto child = [&](const char* name) {
      for (pugi::xml_node array : cells.children("DataArray"))
        if (std::string_view(array.attribute("Name").value()) == name) return array;
      return pugi::xml_node();
    };
    const pugi::xml_node offsetsNode = child("offsets");
    const pugi::xml_node typesNode = child("types");
    const pugi::xml_node connectivityNode = child("connectivity");
    if (!offsetsNode || !typesNode || !connectivityNode) return false;
    const MemoryEstimate charged = memory_;
    try {
      const xml::ArrayLayout offsetsLayout = arrayLayout(offsetsNode);
      const xml::ArrayLayout typesLayout = arrayLayout(typesNode);
      const xml::ArrayLayout connectivityLayout = arrayLayout(connectivityNode);
      for (const xml::ArrayLayout& layout : {offsetsLayout, typesLayout, connectivityLayout})
        if (isFloating(layout.type) || layout.components != 1) return false;
      // Each array's values are checked as they are decoded; `irregular` is set by any thread
      // that finds one outside the regular layout.
      std::atomic<bool> irregular = false;
      const auto checkEach = [&](const xml::ArrayLayout& layout, auto isRegular) {
        xml::ByteSink sink;
        sink.allocate = [](std::uint64_t) { return std::span<std::uint8_t>(); };
        sink.convert = [&, isRegular](std::uint64_t firstByte, std::span<const std::uint8_t> bytes) {
          visitIntegerType(layout.type, [&](auto tag) {
            using T = decltype(tag);
            const std::uint64_t first = firstByte / sizeof(T);
            for (std::size_t i = 0; i < bytes.size() / sizeof(T); ++i) {
              T value;
              std::memcpy(&value, bytes.data() + i * sizeof(T), sizeof(T));
              if (!isRegular(first + i, value)) {
                irregular.store(true, std::memory_order_relaxed);
                return;
              }
            }
          });
        };
        return sink;
      };
      // Charged as this path holds them: offsets and types are only checked (nothing kept), the
      // connectivity goes straight into the cells (one NodeId per value). Too much for the budget
      // here means readCells, which holds int64 copies, would fail too, with its own message.
      decodeArray(offsetsNode, offsetsLayout, {cellCount, "NumberOfCells"}, 0,
                  checkEach(offsetsLayout, [](std::uint64_t cell, auto value) {
                    return nonNegative(value) && static_cast<std::uint64_t>(value) == kHexNodes * (cell + 1);
                  }));
      if (irregular) {
        memory_ = charged;
        return false;
      }
      decodeArray(typesNode, typesLayout, {cellCount, "NumberOfCells"}, 0,
                  checkEach(typesLayout, [](std::uint64_t, auto value) { return value == kHexahedron; }));
      if (irregular) {
        memory_ = charged;
        return false;
      }
      std::vector<mesh::Hex> hexes;
      xml::ByteSink sink;
      sink.allocate = [&](std::uint64_t) {
        resizeInHugePagesTouchedInParallel(hexes, static_cast<std::size_t>(cellCount));
        return std::span<std::uint8_t>();
      };
      static_assert(sizeof(mesh::Hex) == kHexNodes * sizeof(mesh::NodeId), "cells are decoded as consecutive node ids");
      sink.convert = [&](std::uint64_t firstByte, std::span<const std::uint8_t> bytes) {
        visitIntegerType(connectivityLayout.type, [&](auto tag) {
          using T = decltype(tag);
          // The cells as one run of node ids (value i of the array is node i % 8 of cell i / 8).
          mesh::NodeId* out = reinterpret_cast<mesh::NodeId*>(hexes.data()) + firstByte / sizeof(T);
          const std::size_t count = bytes.size() / sizeof(T);
          // Every value is stored and checked without a branch (a few instructions per value,
          // a third of the indexed form's); a chunk with any value out of range marks the file
          // irregular, and the cells written are then dropped.
          bool inRange = true;
          for (std::size_t i = 0; i < count; ++i) {
            T value;
            std::memcpy(&value, bytes.data() + i * sizeof(T), sizeof(T));
            inRange &= nonNegative(value) && static_cast<std::uint64_t>(value) < pointCount;
            out[i] = static_cast<mesh::NodeId>(value);
          }
          if (!inRange) irregular.store(true, std::memory_order_relaxed);
        });
      };
      decodeArray(connectivityNode, connectivityLayout, {kHexNodes * cellCount, "the last offset"},
                  sizeof(mesh::NodeId), sink);
      if (irregular) {
        memory_ = charged;
        return false;
      }
      builder.setHexahedra(std::move(hexes));
      return true;
    } catch (const InputError&) {
      memory_ = charged;
      return false;
    }
  }
};

}  // namespace

mesh::HexMesh parseVtu(std::string_view bytes, const std::string& source, std::uint64_t memoryBudgetBytes,
                       const MappedFile* mapping) {
  return VtuParser(bytes, source, memoryBudgetBytes, mapping).parse();
}

}  // namespace vrf::io