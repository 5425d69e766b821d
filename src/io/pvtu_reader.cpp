#include "vrf/io/pvtu_reader.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <optional>
#include <pugixml.hpp>

#include "vtk_xml_root.h"
#include "vrf/core/error.h"
#include "vrf/io/input_file.h"
#include "vrf/io/mapped_file.h"
#include "vrf/io/piece_paths.h"
#include "vrf/io/vtu_reader.h"
#include "vrf/mesh/node_merge.h"

namespace vrf::io {
namespace {

std::string pieceName(std::size_t index) { return "piece " + std::to_string(index); }

}  // namespace

std::vector<std::filesystem::path> parsePvtuPieceList(std::string_view bytes, const std::filesystem::path& path,
                                                      bool allowOutsidePieces) {
  const std::string source = path.string();
  pugi::xml_document document;
  const pugi::xml_node grid = xml::loadVtkXmlRoot(document, bytes, source, "PUnstructuredGrid");
  PiecePathList pieces(path, allowOutsidePieces);
  for (pugi::xml_node piece : grid.children("Piece"))
    pieces.add(piece.attribute("Source").value(),
               "Piece " + std::to_string(pieces.paths().size()) + " (" + xml::lineOf(bytes, piece.offset_debug()) + ")");
  if (pieces.paths().empty()) throwInputError(source, "PUnstructuredGrid", "no <Piece> element");
  return pieces.paths();
}

mesh::HexMesh readPvtu(const std::filesystem::path& path, const ReadLimits& limits) {
  const std::string source = path.string();
  const std::string text = readInputFile(path);
  const std::vector<std::filesystem::path> list = parsePvtuPieceList(text, path, limits.allowOutsidePieces);
  std::vector<mesh::HexMesh> pieces;
  pieces.reserve(list.size());
  std::uint64_t held = text.size();
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string place = pieceName(i) + " \"" + list[i].filename().string() + "\"";
    std::optional<MappedFile> file;
    try {
      file.emplace(list[i]);
    } catch (const InputError& error) {
      throwInputError(source, place, "cannot read piece file (" + std::string(error.what()) + ")");
    }
    if (held >= limits.memoryBudgetBytes)
      throwInputError(source, place,
                      "the pieces before it already hold an estimated " + describeBytes(held) +
                          ", the memory budget of " + describeBytes(limits.memoryBudgetBytes) +
                          " (raise it with --max-memory)");
    try {
      // Each piece may spend what the pieces before it left of the budget.
      pieces.push_back(parseVtu(file->bytes(), list[i].string(), limits.memoryBudgetBytes - held, &*file));
    } catch (const InputError& error) {
      // One line naming the .pvtu, the piece, then the piece's own "<file>: <place>: <what>".
      throwInputError(source, pieceName(i), error.what());
    }
    held += pieces.back().memoryBytes();
  }
  return mergePieces(std::move(pieces), source);
}

mesh::HexMesh mergePieces(std::vector<mesh::HexMesh> pieces, const std::string& source) {
  return mesh::mergeSharedNodes(std::move(pieces), source);
}

}  // namespace vrf::io
