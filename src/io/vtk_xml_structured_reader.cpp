#include "vrf/io/vtk_xml_structured_reader.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <functional>
#include <optional>
#include <utility>
#include <pugixml.hpp>
#include <vector>

#include "base64.h"
#include "number_list.h"
#include "vrf/core/error.h"
#include "vrf/io/input_file.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/piece_paths.h"
#include "vrf/io/structured_grid.h"
#include "vtk_xml_file.h"

namespace vrf::io {
namespace {

using detail::DecodeError;
using xml::Expected;
using xml::RawArray;

/// The three structured dataset types, by their VTKFile type name.
enum class GridKind { Structured, Rectilinear, Image };

struct KindNames {
  GridKind kind;
  const char* type;          ///< VTKFile type and dataset element of a serial file.
  const char* parallelType;  ///< The same for its parallel form.
  const char* extension;     ///< Of the parallel form, for messages.
};

constexpr std::array<KindNames, 3> kKinds{{{GridKind::Structured, "StructuredGrid", "PStructuredGrid", ".pvts"},
                                           {GridKind::Rectilinear, "RectilinearGrid", "PRectilinearGrid", ".pvtr"},
                                           {GridKind::Image, "ImageData", "PImageData", ".pvti"}}};

const KindNames* kindOfType(std::string_view type) {
  for (const KindNames& names : kKinds)
    if (type == names.type) return &names;
  return nullptr;
}

const KindNames* kindOfParallelType(std::string_view type) {
  for (const KindNames& names : kKinds)
    if (type == names.parallelType) return &names;
  return nullptr;
}

/// Where ImageData puts node (i, j, k): Origin + Direction (Spacing * (i, j, k)).
struct ImageGeometry {
  Vec3d origin = Vec3d::Zero();
  Vec3d spacing = Vec3d::Ones();
  Mat3d direction = Mat3d::Identity();
};

/// One .vts/.vtr/.vti: the shared XML decoding plus what each structured type stores.
class StructuredXmlParser : private xml::VtkXmlFile {
 public:
  StructuredXmlParser(std::string_view bytes, const std::string& source, std::uint64_t memoryBudgetBytes)
      : VtkXmlFile(bytes, source, memoryBudgetBytes) {}

  using WholeSink = std::function<void(const GridExtent& whole, MemoryEstimate& memory)>;
  using PieceSink = std::function<void(StructuredPiece piece, const std::string& place)>;

  /// Parses the file, handing its whole extent, then each piece, to the sinks. `expected`, when
  /// given, is the only dataset type accepted (the pieces of a parallel file).
  void parse(const KindNames* expected, const WholeSink& onWhole, const PieceSink& onPiece) {
    const pugi::xml_node root = loadDocument();
    const std::string_view type = root.attribute("type").value();
    if (const KindNames* parallel = kindOfParallelType(type))
      fail(root, "type is " + std::string(type) + ": this is a " + parallel->extension + ", read it as one");
    const KindNames* kind = kindOfType(type);
    if (!kind)
      fail(root, "type '" + std::string(type) + "' is not a structured dataset (StructuredGrid, RectilinearGrid or ImageData)");
    if (expected && kind != expected)
      fail(root, "type '" + std::string(type) + "' is not " + expected->type + ", the type of the parallel file");
    kind_ = kind->kind;
    readEncodingAttributes(root);
    const pugi::xml_node grid = root.child(kind->type);
    if (!grid) throwInputError(source_, placeOf(root), std::string("no <") + kind->type + "> element");
    const GridExtent whole = extentAttribute(grid, "WholeExtent");
    if (kind_ == GridKind::Image) image_ = readImageGeometry(grid);
    std::vector<pugi::xml_node> pieceNodes;
    for (pugi::xml_node piece : grid.children("Piece")) pieceNodes.push_back(piece);
    if (pieceNodes.empty()) throwInputError(source_, placeOf(grid), "no <Piece> element");
    checkGridDimensions(whole.nodeDims(), source_, placeOf(grid));
    onWhole(whole, memory_);
    for (std::size_t i = 0; i < pieceNodes.size(); ++i) {
      setPiece(pieceNodes.size() > 1, i);
      onPiece(readPiece(pieceNodes[i]), placeOf(pieceNodes[i]));
    }
  }

 private:
  GridExtent extentAttribute(pugi::xml_node node, const char* name) const {
    const pugi::xml_attribute attribute = node.attribute(name);
    if (!attribute) fail(node, std::string("missing ") + name);
    return parseGridExtent(attribute.value(), source_, placeOf(node));
  }

  ImageGeometry readImageGeometry(pugi::xml_node grid) const {
    ImageGeometry geometry;
    const auto vector = [&](const char* name, std::size_t count) -> std::optional<std::vector<double>> {
      const pugi::xml_attribute attribute = grid.attribute(name);
      if (!attribute) return std::nullopt;
      std::optional<std::vector<double>> values = parseNumberList<double>(attribute.value(), count);
      if (!values)
        fail(grid, std::string(name) + " \"" + std::string(attribute.value()).substr(0, 80) + "\" is not " +
                       std::to_string(count) + " finite numbers");
      return values;
    };
    if (const auto origin = vector("Origin", 3)) geometry.origin = Vec3d((*origin)[0], (*origin)[1], (*origin)[2]);
    if (const auto spacing = vector("Spacing", 3))
      geometry.spacing = Vec3d((*spacing)[0], (*spacing)[1], (*spacing)[2]);
    if (const auto direction = vector("Direction", 9))
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) geometry.direction(r, c) = (*direction)[static_cast<std::size_t>(3 * r + c)];
    return geometry;
  }

  StructuredPiece readPiece(pugi::xml_node node) {
    StructuredPiece piece;
    piece.extent = extentAttribute(node, "Extent");
    const std::array<std::uint64_t, 3> dims = piece.extent.nodeDims();
    // The piece's own counts, checked like a whole grid's before anything is allocated.
    const std::uint64_t nodes = checkGridDimensions(dims, source_, placeOf(node));
    const std::uint64_t cells = (dims[0] - 1) * (dims[1] - 1) * (dims[2] - 1);
    switch (kind_) {
      case GridKind::Structured:
        piece.points = readPoints(node, nodes);
        break;
      case GridKind::Rectilinear:
        piece.points = rectilinearPoints(node, dims);
        break;
      case GridKind::Image:
        piece.points = imagePoints(node, piece.extent);
        break;
    }
    readFields(node.child("PointData"), {nodes, "the points of the piece's Extent"}, true, piece.pointData, nullptr);
    readFields(node.child("CellData"), {cells, "the cells of the piece's Extent"}, false, piece.cellData, nullptr);
    piece.pointGhost = takeGhostArray(piece.pointData, source_, placeOf(node) + " PointData");
    piece.cellGhost = takeGhostArray(piece.cellData, source_, placeOf(node) + " CellData");
    return piece;
  }

  std::vector<Vec3f> readPoints(pugi::xml_node piece, std::uint64_t pointCount) const {
    const pugi::xml_node points = piece.child("Points");
    if (!points) fail(piece, "missing <Points>");
    const pugi::xml_node node = points.child("DataArray");
    if (!node) fail(points, "missing DataArray");
    // Held: the floats, then the Vec3f points built from them.
    const RawArray array = readArray(node, {pointCount, "the points of the piece's Extent"}, 2 * sizeof(float));
    if (array.components != 3) fail(node, "NumberOfComponents must be 3, not " + std::to_string(array.components));
    const std::vector<float> values = xml::toFloats(array);
    std::vector<Vec3f> result(static_cast<std::size_t>(pointCount));
    for (std::size_t i = 0; i < result.size(); ++i)
      result[i] = Vec3f(values[3 * i], values[3 * i + 1], values[3 * i + 2]);
    return result;
  }

  std::vector<Vec3f> rectilinearPoints(pugi::xml_node piece, const std::array<std::uint64_t, 3>& dims) const {
    const pugi::xml_node coordinates = piece.child("Coordinates");
    if (!coordinates) fail(piece, "missing <Coordinates>");
    static constexpr std::array<const char*, 3> kBasis{"the Extent's nodes along i", "the Extent's nodes along j",
                                                       "the Extent's nodes along k"};
    std::array<std::vector<float>, 3> axes;
    std::size_t axis = 0;
    for (pugi::xml_node node : coordinates.children("DataArray")) {
      if (axis == 3) fail(node, "a fourth coordinate array (expected one each for x, y and z)");
      const RawArray array = readArray(node, {dims[axis], kBasis[axis]});
      if (array.components != 1) fail(node, "NumberOfComponents must be 1, not " + std::to_string(array.components));
      axes[axis++] = xml::toFloats(array);
    }
    if (axis != 3) fail(coordinates, "holds " + std::to_string(axis) + " coordinate arrays, expected 3 (x, y, z)");
    memory_.add(saturatingProduct(dims[0], dims[1], dims[2] * sizeof(Vec3f)), placeOf(coordinates), "the grid's points");
    std::vector<Vec3f> points;
    points.reserve(static_cast<std::size_t>(dims[0] * dims[1] * dims[2]));
    for (const float z : axes[2])
      for (const float y : axes[1])
        for (const float x : axes[0]) points.emplace_back(x, y, z);
    return points;
  }

  std::vector<Vec3f> imagePoints(pugi::xml_node piece, const GridExtent& extent) const {
    const std::array<std::uint64_t, 3> dims = extent.nodeDims();
    memory_.add(saturatingProduct(dims[0], dims[1], dims[2] * sizeof(Vec3f)), placeOf(piece), "the grid's points");
    std::vector<Vec3f> points;
    points.reserve(static_cast<std::size_t>(dims[0] * dims[1] * dims[2]));
    for (std::int64_t k = extent.lo[2]; k <= extent.hi[2]; ++k)
      for (std::int64_t j = extent.lo[1]; j <= extent.hi[1]; ++j)
        for (std::int64_t i = extent.lo[0]; i <= extent.hi[0]; ++i) {
          const Vec3d index(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
          points.push_back((image_.origin + image_.direction * image_.spacing.cwiseProduct(index)).cast<float>());
        }
    return points;
  }

  GridKind kind_ = GridKind::Structured;
  ImageGeometry image_;
};

}  // namespace

bool isXmlStructuredPath(const std::filesystem::path& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".vts" || ext == ".vtr" || ext == ".vti";
}

bool isParallelXmlStructuredPath(const std::filesystem::path& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".pvts" || ext == ".pvtr" || ext == ".pvti";
}

mesh::HexMesh parseVtkXmlStructured(std::string_view bytes, const std::string& source, std::uint64_t memoryBudgetBytes) {
  StructuredXmlParser parser(bytes, source, memoryBudgetBytes);
  std::optional<StructuredAssembly> assembly;
  parser.parse(
      nullptr, [&](const GridExtent& whole, MemoryEstimate& memory) { assembly.emplace(whole, source, memory); },
      [&](StructuredPiece piece, const std::string& place) { assembly->add(std::move(piece), place, true); });
  return assembly->finish();
}

namespace {

/// What a .pvts/.pvtr/.pvti declares: its dataset type, whole extent and piece files.
struct ParallelHeader {
  const KindNames* kind = nullptr;
  GridExtent whole;
  std::vector<std::filesystem::path> pieces;
};

ParallelHeader parseParallelHeader(std::string_view text, const std::filesystem::path& path, bool allowOutsidePieces) {
  const std::string source = path.string();
  pugi::xml_document document;
  const auto lineAt = [&](std::ptrdiff_t offset) {
    if (offset < 0) return std::string();
    const auto end = std::min(static_cast<std::size_t>(offset), text.size());
    return "line " + std::to_string(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(end), '\n') + 1);
  };
  const pugi::xml_parse_result result = document.load_buffer(text.data(), text.size());
  if (!result) throwInputError(source, lineAt(result.offset), std::string("XML error: ") + result.description());
  const pugi::xml_node root = document.child("VTKFile");
  if (!root) throwInputError(source, "", "no <VTKFile> root element (not a VTK XML file)");
  const std::string_view type = root.attribute("type").value();
  ParallelHeader header;
  header.kind = kindOfParallelType(type);
  if (!header.kind)
    throwInputError(source, "VTKFile (" + lineAt(root.offset_debug()) + ")",
                    "type '" + std::string(type) + "' is not PStructuredGrid, PRectilinearGrid or PImageData");
  const pugi::xml_node grid = root.child(header.kind->parallelType);
  if (!grid) throwInputError(source, "VTKFile", std::string("no <") + header.kind->parallelType + "> element");
  const std::string gridPlace = std::string(header.kind->parallelType) + " (" + lineAt(grid.offset_debug()) + ")";
  const pugi::xml_attribute wholeAttribute = grid.attribute("WholeExtent");
  if (!wholeAttribute) throwInputError(source, gridPlace, "missing WholeExtent");
  header.whole = parseGridExtent(wholeAttribute.value(), source, gridPlace);
  checkGridDimensions(header.whole.nodeDims(), source, gridPlace);
  PiecePathList pieces(path, allowOutsidePieces);
  for (pugi::xml_node piece : grid.children("Piece"))
    pieces.add(piece.attribute("Source").value(),
               "Piece " + std::to_string(pieces.paths().size()) + " (" + lineAt(piece.offset_debug()) + ")");
  if (pieces.paths().empty()) throwInputError(source, gridPlace, "no <Piece> element");
  header.pieces = pieces.paths();
  return header;
}

}  // namespace

std::vector<std::filesystem::path> parseParallelStructuredPieceList(std::string_view bytes,
                                                                    const std::filesystem::path& path,
                                                                    bool allowOutsidePieces) {
  return parseParallelHeader(bytes, path, allowOutsidePieces).pieces;
}

mesh::HexMesh readParallelVtkXmlStructured(const std::filesystem::path& path, const ReadLimits& limits) {
  const std::string source = path.string();
  const std::string text = readInputFile(path);
  MemoryEstimate memory(limits.memoryBudgetBytes, source);
  memory.add(saturatingProduct(text.size(), 2), "", "the file");
  const ParallelHeader header = parseParallelHeader(text, path, limits.allowOutsidePieces);
  const KindNames* kind = header.kind;
  const GridExtent& whole = header.whole;
  const std::vector<std::filesystem::path>& pieces = header.pieces;
  StructuredAssembly assembly(whole, source, memory);
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const std::filesystem::path& piecePath = pieces[i];
    const std::string place = "piece " + std::to_string(i) + " \"" + piecePath.filename().string() + "\"";
    std::string bytes;
    try {
      bytes = readInputFile(piecePath);
    } catch (const InputError& error) {
      throwInputError(source, place, "cannot read piece file (" + std::string(error.what()) + ")");
    }
    if (memory.bytes() >= memory.budget())
      throwInputError(source, place,
                      "the grid and the pieces before it already hold an estimated " + describeBytes(memory.bytes()) +
                          ", the memory budget of " + describeBytes(memory.budget()) + " (raise it with --max-memory)");
    const std::string pieceSource = piecePath.string();  // outlives the parser, which refers to it
    std::vector<std::pair<StructuredPiece, std::string>> read;
    try {
      // Each piece may spend what the grid and the pieces before it left of the budget.
      StructuredXmlParser parser(bytes, pieceSource, memory.budget() - memory.bytes());
      parser.parse(
          kind, [](const GridExtent&, MemoryEstimate&) {},
          [&](StructuredPiece piece, const std::string& piecePlace) { read.emplace_back(std::move(piece), piecePlace); });
    } catch (const InputError& error) {
      // One line naming the parallel file, the piece, then the piece's own "<file>: <place>: <what>".
      throwInputError(source, "piece " + std::to_string(i), error.what());
    }
    for (auto& [piece, piecePlace] : read) assembly.add(std::move(piece), place + " " + piecePlace, false);
  }
  return assembly.finish();
}

}  // namespace vrf::io
