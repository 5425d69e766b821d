#include "vrf/io/pvtu_reader.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <pugixml.hpp>
#include <unordered_map>

#include "vrf/core/error.h"
#include "vrf/io/input_file.h"
#include "vrf/io/listed_file.h"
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

std::vector<std::filesystem::path> parsePvtuPieceList(std::string_view bytes, const std::filesystem::path& path,
                                                      bool allowOutsidePieces) {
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
  // Lexically normal piece path -> its index: a piece named twice would be read and merged twice
  // (a .pvtu naming one piece 100,000 times runs for minutes), so it is refused at once.
  std::unordered_map<std::string, std::size_t> seen;
  for (pugi::xml_node piece : grid.children("Piece")) {
    const std::string_view name = piece.attribute("Source").value();
    const std::string place = "Piece " + std::to_string(pieces.size()) + " (" + lineAt(bytes, piece.offset_debug()) + ")";
    if (name.empty()) throwInputError(source, place, "missing Source");
    const auto [resolved, outside] = resolveListedFile(path, name);
    if (outside && !allowOutsidePieces)
      throwInputError(source, place,
                      "Source \"" + std::string(name) +
                          "\" leaves the folder of the .pvtu; pieces must lie in it or below it "
                          "(--allow-outside-pieces follows such paths)");
    const auto [earlier, inserted] = seen.emplace(resolved.string(), pieces.size());
    if (!inserted)
      throwInputError(source, place,
                      "Source \"" + std::string(name) + "\" names the same file as piece " +
                          std::to_string(earlier->second) + "; every piece must be listed once");
    pieces.push_back(resolved);
  }
  if (pieces.empty()) throwInputError(source, "PUnstructuredGrid", "no <Piece> element");
  return pieces;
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
    std::string bytes;
    try {
      bytes = readInputFile(list[i]);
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
      pieces.push_back(parseVtu(bytes, list[i].string(), limits.memoryBudgetBytes - held));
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
