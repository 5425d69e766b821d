#include "vrf/io/pvtu_reader.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <pugixml.hpp>
#include <unordered_map>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/io/vtu_reader.h"
#include "vrf/mesh/node_merge.h"

namespace vrf::io {
namespace {

std::string lineAt(std::string_view bytes, std::ptrdiff_t offset) {
  if (offset < 0) return "";
  const auto end = std::min(static_cast<std::size_t>(offset), bytes.size());
  return "line " +
         std::to_string(std::count(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(end), '\n') + 1);
}

std::string pieceName(std::size_t index) { return "piece " + std::to_string(index); }

}  // namespace

std::vector<std::filesystem::path> parsePvtuPieceList(std::string_view bytes, const std::filesystem::path& path) {
  const std::string source = path.string();
  pugi::xml_document document;
  const pugi::xml_parse_result result = document.load_buffer(bytes.data(), bytes.size());
  if (!result) throwInputError(source, lineAt(bytes, result.offset), std::string("XML error: ") + result.description());
  const pugi::xml_node root = document.child("VTKFile");
  if (!root) throwInputError(source, "", "no <VTKFile> root element (not a VTK XML file)");
  const std::string_view type = root.attribute("type").value();
  if (type != "PUnstructuredGrid")
    throwInputError(source, "VTKFile (" + lineAt(bytes, root.offset_debug()) + ")",
                    "type '" + std::string(type) + "' is not PUnstructuredGrid");
  const pugi::xml_node grid = root.child("PUnstructuredGrid");
  if (!grid) throwInputError(source, "VTKFile", "no <PUnstructuredGrid> element");
  std::vector<std::filesystem::path> pieces;
  for (pugi::xml_node piece : grid.children("Piece")) {
    const std::string_view name = piece.attribute("Source").value();
    if (name.empty())
      throwInputError(source,
                      "Piece " + std::to_string(pieces.size()) + " (" + lineAt(bytes, piece.offset_debug()) + ")",
                      "missing Source");
    const std::filesystem::path piecePath(name);
    pieces.push_back(piecePath.is_absolute() ? piecePath : path.parent_path() / piecePath);
  }
  if (pieces.empty()) throwInputError(source, "PUnstructuredGrid", "no <Piece> element");
  return pieces;
}

mesh::HexMesh readPvtu(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::vector<std::filesystem::path> list = parsePvtuPieceList(readWholeFile(path), path);
  std::vector<mesh::HexMesh> pieces;
  pieces.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    std::string bytes;
    try {
      bytes = readWholeFile(list[i]);
    } catch (const InputError& error) {
      throwInputError(source, pieceName(i) + " \"" + list[i].filename().string() + "\"",
                      "cannot read piece file (" + std::string(error.what()) + ")");
    }
    pieces.push_back(parseVtu(bytes, list[i].string()));
  }
  return mergePieces(std::move(pieces), source);
}

mesh::HexMesh mergePieces(std::vector<mesh::HexMesh> pieces, const std::string& source) {
  return mesh::mergeSharedNodes(std::move(pieces), source);
}

}  // namespace vrf::io
