#include "vrf/io/vtu_reader.h"

#include <cstdint>
#include <pugixml.hpp>
#include <span>
#include <string>
#include <vector>

#include "base64.h"
#include "vrf/core/error.h"
#include "vrf/core/scalar_type.h"
#include "vrf/io/pvtu_reader.h"
#include "vrf/mesh/mesh_builder.h"
#include "vtk_xml_file.h"

namespace vrf::io {
namespace {

using detail::DecodeError;
using xml::Expected;
using xml::RawArray;

/// A .vtu: the shared VTK XML decoding plus the cells and fields of UnstructuredGrid pieces.
class VtuParser : private xml::VtkXmlFile {
 public:
  VtuParser(std::string_view bytes, const std::string& source, std::uint64_t memoryBudgetBytes)
      : VtkXmlFile(bytes, source, memoryBudgetBytes) {}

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
    const RawArray array = readArray(node, {pointCount, "NumberOfPoints"}, 2 * sizeof(float));
    if (array.components != 3) fail(node, "NumberOfComponents must be 3, not " + std::to_string(array.components));
    const std::vector<float> values = toFloats(array);
    std::vector<Vec3f> result(static_cast<std::size_t>(pointCount));
    for (std::size_t i = 0; i < result.size(); ++i)
      result[i] = Vec3f(values[3 * i], values[3 * i + 1], values[3 * i + 2]);
    return result;
  }

  void readCells(pugi::xml_node piece, std::uint64_t pointCount, std::uint64_t cellCount,
                 mesh::MeshBuilder& builder) const {
    const pugi::xml_node cells = piece.child("Cells");
    if (!cells) {
      if (cellCount == 0) return;
      fail(piece, "missing <Cells>");
    }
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
};

}  // namespace

mesh::HexMesh parseVtu(std::string_view bytes, const std::string& source, std::uint64_t memoryBudgetBytes) {
  return VtuParser(bytes, source, memoryBudgetBytes).parse();
}

}  // namespace vrf::io