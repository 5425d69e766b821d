#include "vrf/io/pvtu_reader.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <pugixml.hpp>
#include <unordered_map>

#include "vrf/core/error.h"
#include "vrf/io/input_file.h"
#include "vrf/io/vtu_reader.h"

namespace vrf::io {
namespace {

std::string lineAt(std::string_view bytes, std::ptrdiff_t offset) {
  if (offset < 0) return "";
  const auto end = std::min(static_cast<std::size_t>(offset), bytes.size());
  return "line " +
         std::to_string(std::count(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(end), '\n') + 1);
}

std::string pieceName(std::size_t index) { return "piece " + std::to_string(index); }

/// Pieces must carry the same arrays: a field present on only some nodes could not be rendered.
void checkSameArrays(const mesh::FieldSet& first, const mesh::FieldSet& other, const char* kind, std::size_t index,
                     const std::string& source) {
  for (const mesh::DataArray& array : first.arrays()) {
    const mesh::DataArray* match = other.find(array.name);
    if (!match)
      throwInputError(source, pieceName(index),
                      std::string("has no ") + kind + " array \"" + array.name + "\" (piece 0 has it)");
    if (match->components != array.components)
      throwInputError(source, pieceName(index),
                      std::string(kind) + " array \"" + array.name + "\" has " + std::to_string(match->components) +
                          " components, piece 0 has " + std::to_string(array.components));
  }
  for (const mesh::DataArray& array : other.arrays())
    if (!first.find(array.name))
      throwInputError(source, pieceName(index),
                      std::string("has ") + kind + " array \"" + array.name + "\" that piece 0 lacks");
}

/// The exact bit patterns of a node's coordinates, with -0 folded onto +0 (equal values).
struct CoordinateKey {
  std::uint32_t x, y, z;
  bool operator==(const CoordinateKey&) const = default;
};

struct CoordinateKeyHash {
  std::size_t operator()(const CoordinateKey& key) const {
    std::uint64_t h = key.x;
    h = h * 0x9E3779B97F4A7C15ull ^ key.y;
    h = h * 0x9E3779B97F4A7C15ull ^ key.z;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

CoordinateKey coordinateKey(const Vec3f& p) {
  const auto bits = [](float v) { return std::bit_cast<std::uint32_t>(v == 0.0f ? 0.0f : v); };
  return {bits(p.x()), bits(p.y()), bits(p.z())};
}

/// Merges nodes whose key (from keyOf(piece, node)) matches one of an earlier piece. Nodes of one
/// piece never merge with each other: a piece may hold coincident nodes on purpose (baffles).
template <class Key, class Hash, class KeyOf>
mesh::HexMesh mergeBy(std::vector<mesh::HexMesh>& pieces, const std::string& source, bool keepIds, KeyOf keyOf) {
  mesh::HexMesh merged;
  std::size_t totalNodes = 0;
  std::size_t totalCells = 0;
  for (const mesh::HexMesh& piece : pieces) {
    totalNodes += piece.nodeCount();
    totalCells += piece.cellCount();
    merged.voxelsConverted += piece.voxelsConverted;
  }
  if (totalCells > mesh::kMaxCells)
    throwInputError(
        source, "",
        std::to_string(totalCells) + " cells exceed the 32-bit limit of " + std::to_string(mesh::kMaxCells));
  const mesh::HexMesh& first = pieces.front();
  for (const mesh::DataArray& array : first.pointData.arrays())
    merged.pointData.add({array.name, array.components, {}, array.sourceType});
  for (const mesh::DataArray& array : first.cellData.arrays())
    merged.cellData.add({array.name, array.components, {}, array.sourceType});
  merged.cells.reserve(totalCells);

  std::unordered_map<Key, mesh::NodeId, Hash> known;
  known.reserve(totalNodes);
  std::vector<std::pair<Key, mesh::NodeId>> added;
  std::vector<mesh::NodeId> remap;
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    const mesh::HexMesh& piece = pieces[p];
    remap.assign(piece.nodeCount(), 0);
    added.clear();
    for (std::size_t node = 0; node < piece.nodeCount(); ++node) {
      const Key key = keyOf(piece, node);
      if (const auto found = known.find(key); found != known.end()) {
        remap[node] = found->second;
        continue;
      }
      if (merged.points.size() >= mesh::kMaxNodes)
        throwInputError(source, pieceName(p),
                        "merged mesh exceeds the 32-bit node limit of " + std::to_string(mesh::kMaxNodes));
      const auto id = static_cast<mesh::NodeId>(merged.points.size());
      remap[node] = id;
      added.emplace_back(key, id);
      merged.points.push_back(piece.points[node]);
      if (keepIds) merged.globalNodeIds.push_back(piece.globalNodeIds[node]);
      for (mesh::DataArray& out : merged.pointData.arrays()) {
        const mesh::DataArray& in = *piece.pointData.find(out.name);
        const auto c = static_cast<std::size_t>(in.components);
        out.values.insert(out.values.end(), in.values.begin() + static_cast<std::ptrdiff_t>(node * c),
                          in.values.begin() + static_cast<std::ptrdiff_t>((node + 1) * c));
      }
    }
    for (const auto& [key, id] : added) known.emplace(key, id);
    for (mesh::Hex cell : piece.cells) {
      for (mesh::NodeId& node : cell) node = remap[node];
      merged.cells.push_back(cell);
    }
    for (mesh::DataArray& out : merged.cellData.arrays()) {
      const mesh::DataArray& in = *piece.cellData.find(out.name);
      out.values.insert(out.values.end(), in.values.begin(), in.values.end());
    }
  }
  return merged;
}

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
    const std::filesystem::path piecePath = std::filesystem::path(name).lexically_normal();
    // A relative path whose normal form starts with ".." climbs out of the .pvtu's folder.
    const bool outside = piecePath.is_absolute() || piecePath.has_root_name() ||
                         (!piecePath.empty() && *piecePath.begin() == "..");
    if (outside && !allowOutsidePieces)
      throwInputError(source, place,
                      "Source \"" + std::string(name) +
                          "\" leaves the folder of the .pvtu; pieces must lie in it or below it "
                          "(--allow-outside-pieces follows such paths)");
    const std::filesystem::path resolved =
        (piecePath.is_absolute() ? piecePath : path.parent_path() / piecePath).lexically_normal();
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
  if (pieces.empty()) return {};
  if (pieces.size() == 1) return std::move(pieces.front());
  for (std::size_t i = 1; i < pieces.size(); ++i) {
    checkSameArrays(pieces.front().pointData, pieces[i].pointData, "point", i, source);
    checkSameArrays(pieces.front().cellData, pieces[i].cellData, "cell", i, source);
  }
  // A piece without nodes has nothing to match, so it does not veto merging by ids.
  const bool byIds = std::all_of(pieces.begin(), pieces.end(),
                                 [](const mesh::HexMesh& piece) {
                                   return piece.globalNodeIds.size() == piece.nodeCount() &&
                                          (!piece.globalNodeIds.empty() || piece.points.empty());
                                 }) &&
                     std::any_of(pieces.begin(), pieces.end(),
                                 [](const mesh::HexMesh& piece) { return !piece.globalNodeIds.empty(); });
  if (byIds)
    return mergeBy<std::int64_t, std::hash<std::int64_t>>(
        pieces, source, true, [](const mesh::HexMesh& piece, std::size_t node) { return piece.globalNodeIds[node]; });
  return mergeBy<CoordinateKey, CoordinateKeyHash>(
      pieces, source, false,
      [](const mesh::HexMesh& piece, std::size_t node) { return coordinateKey(piece.points[node]); });
}

}  // namespace vrf::io
