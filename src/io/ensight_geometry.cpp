// EnSight Gold geometry and variable files (ensight_reader.h): the parts, their coordinates and
// element blocks, and the per-node and per-element values that follow the same layout.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <unordered_map>

#include "ensight_cursor.h"
#include "vrf/core/error.h"
#include "vrf/io/ensight_reader.h"
#include "vrf/mesh/node_merge.h"

namespace vrf::io {
namespace {

using ensight::Cursor;

/// An element type of the EnSight Gold set: nodes per element (0 for nsided/nfaced, whose
/// elements list their own sizes) and dimension.
struct ElementType {
  std::string_view name;
  int nodes;
  int dimension;
};

constexpr ElementType kElementTypes[] = {
    {"point", 1, 0},     {"bar2", 2, 1},       {"bar3", 3, 1},    {"tria3", 3, 2},    {"tria6", 6, 2},
    {"quad4", 4, 2},     {"quad8", 8, 2},      {"nsided", 0, 2},  {"tetra4", 4, 3},   {"tetra10", 10, 3},
    {"pyramid5", 5, 3},  {"pyramid13", 13, 3}, {"penta6", 6, 3},  {"penta15", 15, 3}, {"hexa8", 8, 3},
    {"hexa20", 20, 3},   {"nfaced", 0, 3}};

struct BlockType {
  const ElementType* type = nullptr;
  bool ghost = false;  ///< "g_" types: cells owned by another partition's files.
};

std::optional<BlockType> findBlockType(std::string_view name) {
  BlockType block;
  if (name.starts_with("g_")) {
    block.ghost = true;
    name.remove_prefix(2);
  }
  for (const ElementType& type : kElementTypes)
    if (type.name == name) {
      block.type = &type;
      return block;
    }
  return std::nullopt;
}

/// "node id given" -> whether ids are listed in the file (given and ignore list them; off and
/// assign do not).
bool idsListed(const Cursor& cursor, const std::string& record, std::string_view kind) {
  // Writers differ in case and spacing ("node id  given", "Node ID Given").
  std::string line;
  for (char ch : record) {
    if (ch == ' ' || ch == '\t') {
      if (!line.empty() && line.back() != ' ') line += ' ';
    } else {
      line += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    }
  }
  const std::string prefix = std::string(kind) + " id ";
  if (!line.starts_with(prefix))
    cursor.fail("expected '" + prefix + "<off|given|assign|ignore>', got '" + line.substr(0, 40) + "'");
  const std::string value = line.substr(prefix.size());
  if (value == "given" || value == "ignore") return true;
  if (value == "off" || value == "assign") return false;
  cursor.fail("unknown " + std::string(kind) + " id option '" + value.substr(0, 40) + "' (expected off, given, assign or ignore)");
}

std::string partName(const EnsightPart& part) {
  return "part " + std::to_string(part.number) + " \"" + part.description.substr(0, 40) + "\"";
}

std::string countList(const std::map<std::string, std::uint64_t>& counts) {
  std::string out;
  for (const auto& [type, count] : counts) {
    if (!out.empty()) out += ", ";
    out += std::to_string(count) + " " + type;
  }
  return out;
}

/// Reads every block of one part after its coordinates; hexa8 cells go into `piece`.
class PartReader {
 public:
  PartReader(Cursor& cursor, MemoryEstimate& memory, bool elementIds, std::map<std::string, std::uint64_t>& other3d,
             std::uint64_t& hexa8Total)
      : c_(cursor), memory_(memory), elementIds_(elementIds), other3d_(other3d), hexa8Total_(hexa8Total) {}

  /// Reads blocks until the next "part" or the end; returns that keyword (nullopt at the end).
  std::optional<std::string> readBlocks(EnsightPart& part, mesh::HexMesh& piece) {
    std::optional<std::string> keyword = c_.readKeyword();
    while (keyword && *keyword != "part") {
      const std::optional<BlockType> block = findBlockType(*keyword);
      if (!block) c_.fail("unknown element type '" + keyword->substr(0, 40) + "' in " + partName(part));
      const ElementType& type = *block->type;
      const std::string& name = *keyword;
      const std::uint64_t perElement = static_cast<std::uint64_t>(std::max(type.nodes, 1)) + (elementIds_ ? 1 : 0);
      const std::uint64_t count = c_.readCount(name + " elements", perElement);
      if (elementIds_) c_.skipValues(count, name + " element ids");
      EnsightPart::Block record{name, count, 0};
      if (type.name == "nsided" || type.name == "nfaced") {
        skipPolyElements(type, count, name);
      } else if (type.name == "hexa8" && !block->ghost) {
        record.firstCell = piece.cells.size();
        readHexahedra(part, piece, count);
      } else {
        c_.skipValues(count * static_cast<std::uint64_t>(type.nodes), name + " connectivity");
      }
      if (count > 0) {
        if (block->ghost) ++ghostBlocks_;
        else if (type.dimension == 3 && type.name != "hexa8") other3d_[name] += count;
        if (!block->ghost && type.dimension == 3) volume_ = true;
        if (!block->ghost && type.dimension < 3) lowerCount_[name] += count;
      }
      part.blocks.push_back(std::move(record));
      keyword = c_.readKeyword();
    }
    return keyword;
  }

  bool volume() const { return volume_; }
  std::size_t ghostBlocks() const { return ghostBlocks_; }
  const std::map<std::string, std::uint64_t>& lowerDimensional() const { return lowerCount_; }

 private:
  void readHexahedra(const EnsightPart& part, mesh::HexMesh& piece, std::uint64_t count) {
    memory_.add(saturatingProduct(count, sizeof(mesh::Hex)), c_.place(), "hexa8 connectivity");
    hexa8Total_ += count;
    if (hexa8Total_ > mesh::kMaxCells)
      c_.fail(std::to_string(hexa8Total_) + " hexa8 cells exceed the 32-bit limit of " + std::to_string(mesh::kMaxCells));
    piece.cells.reserve(piece.cells.size() + static_cast<std::size_t>(count));
    const auto nodes = static_cast<std::int64_t>(part.nodes);
    for (std::uint64_t e = 0; e < count; ++e) {
      mesh::Hex hex{};
      for (std::size_t k = 0; k < 8; ++k) {
        const std::int32_t id = c_.readInt("hexa8 connectivity");
        // Connectivity indexes the part's own coordinates from 1, whatever the node ids are.
        if (id < 1 || id > nodes)
          c_.fail("hexa8 element " + std::to_string(e + 1) + " of " + partName(part) + ": node " + std::to_string(id) +
                  " out of range [1, " + std::to_string(nodes) + "]");
        hex[k] = static_cast<mesh::NodeId>(id - 1);
      }
      piece.cells.push_back(hex);
    }
  }

  /// nsided: a size per element, then the nodes; nfaced: faces per element, nodes per face, then
  /// the nodes. Sizes are summed as read (nothing allocated) and the sums checked against the file.
  void skipPolyElements(const ElementType& type, std::uint64_t count, const std::string& name) {
    std::uint64_t items = count;
    const int levels = type.name == "nfaced" ? 2 : 1;
    for (int level = 0; level < levels; ++level) {
      c_.requireValues(items, name + " sizes");
      std::uint64_t sum = 0;
      for (std::uint64_t i = 0; i < items; ++i) {
        const std::int32_t size = c_.readInt(name + " sizes");
        if (size < 0) c_.fail("negative size " + std::to_string(size) + " in " + name);
        sum += static_cast<std::uint64_t>(size);
      }
      items = sum;
    }
    c_.skipValues(items, name + " connectivity");
  }

  Cursor& c_;
  MemoryEstimate& memory_;
  bool elementIds_;
  std::map<std::string, std::uint64_t>& other3d_;
  std::uint64_t& hexa8Total_;
  bool volume_ = false;
  std::size_t ghostBlocks_ = 0;
  std::map<std::string, std::uint64_t> lowerCount_;
};

}  // namespace

EnsightGeometry parseEnsightGeometry(std::string_view bytes, const std::string& source, MemoryEstimate& memory) {
  Cursor c(bytes, source, Cursor::Encoding::Detect);
  EnsightGeometry geometry;
  geometry.binary = c.binary();
  (void)c.readDescription("first description line");
  (void)c.readDescription("second description line");
  const bool nodeIds = idsListed(c, c.readDescription("node id line"), "node");
  const bool elementIds = idsListed(c, c.readDescription("element id line"), "element");
  std::optional<std::string> keyword = c.readKeyword();
  if (keyword && *keyword == "extents") {
    c.skipValues(6, "extents");
    keyword = c.readKeyword();
  }
  std::map<std::string, std::uint64_t> other3d;
  std::unordered_map<int, std::size_t> partIndex;  // part number -> index: each number once
  std::uint64_t hexa8Total = 0;
  std::uint64_t nodeTotal = 0;
  constexpr std::size_t kSkippedPartNotes = 5;
  std::size_t skippedParts = 0;
  while (keyword) {
    if (*keyword != "part") c.fail("expected 'part', got '" + keyword->substr(0, 40) + "'");
    EnsightPart part;
    part.number = c.readPartNumber();
    if (!partIndex.emplace(part.number, geometry.parts.size()).second)
      c.fail("part " + std::to_string(part.number) + " appears twice");
    part.description = c.readDescription("part description");
    keyword = c.readKeyword();
    if (keyword && keyword->starts_with("block"))
      c.fail(partName(part) + " is a structured part ('" + keyword->substr(0, 40) +
             "'); vrf reads unstructured parts (coordinates and element blocks) only");
    if (!keyword || *keyword != "coordinates")
      c.fail("expected 'coordinates' in " + partName(part) + ", got '" + (keyword ? keyword->substr(0, 40) : "end of file") + "'");
    part.nodes = c.readCount("coordinates", 3 + (nodeIds ? 1 : 0));
    if (nodeIds) c.skipValues(part.nodes, "node ids");
    nodeTotal += part.nodes;
    if (nodeTotal > mesh::kMaxNodes)
      c.fail(std::to_string(nodeTotal) + " nodes exceed the 32-bit limit of " + std::to_string(mesh::kMaxNodes));
    memory.add(saturatingProduct(part.nodes, sizeof(Vec3f)), c.place(), "coordinates");
    mesh::HexMesh piece;
    piece.points.resize(static_cast<std::size_t>(part.nodes), Vec3f::Zero());
    for (int axis = 0; axis < 3; ++axis)
      for (Vec3f& p : piece.points) p[axis] = c.readFloat("coordinates");
    PartReader reader(c, memory, elementIds, other3d, hexa8Total);
    keyword = reader.readBlocks(part, piece);
    const std::string name = partName(part);
    if (reader.ghostBlocks() > 0)
      geometry.notes.push_back(source + ": " + name + ": ghost element blocks (g_ types) skipped");
    if (!reader.volume()) {
      ++skippedParts;
      if (skippedParts <= kSkippedPartNotes)
        geometry.notes.push_back(source + ": " + name + ": skipped, it has no 3-D elements (" +
                                 (reader.lowerDimensional().empty() ? std::string("none")
                                                                    : countList(reader.lowerDimensional())) +
                                 "; a boundary patch or surface)");
    } else {
      if (!reader.lowerDimensional().empty())
        geometry.notes.push_back(source + ": " + name + ": its " + countList(reader.lowerDimensional()) +
                                 " elements are skipped (vrf keeps the 3-D elements)");
      if (!piece.cells.empty()) {
        part.piece = static_cast<int>(geometry.pieces.size());
        geometry.pieces.push_back(std::move(piece));
      }
    }
    geometry.parts.push_back(std::move(part));
  }
  // Solvers write a part per boundary patch, hundreds at times: the first few are named.
  if (skippedParts > kSkippedPartNotes)
    geometry.notes.push_back(source + ": " + std::to_string(skippedParts - kSkippedPartNotes) +
                             " more parts without 3-D elements skipped");
  if (!other3d.empty()) {
    std::uint64_t total = hexa8Total;
    for (const auto& [type, count] : other3d) total += count;
    std::map<std::string, std::uint64_t> all = other3d;
    all["hexa8"] = hexa8Total;
    throwInputError(source, "elements",
                    std::to_string(total - hexa8Total) + " of " + std::to_string(total) +
                        " 3-D elements are not hexa8 (" + countList(all) + "); vrf renders hexahedral meshes only");
  }
  return geometry;
}

namespace {

/// "hexa8 undef" -> ("hexa8", undef). "partial" blocks are refused.
struct BlockHeader {
  std::string type;
  bool undef = false;
};

BlockHeader blockHeader(const Cursor& c, const std::string& keyword) {
  const std::size_t space = keyword.find(' ');
  BlockHeader header{keyword.substr(0, space), false};
  if (space == std::string::npos) return header;
  std::string modifier = keyword.substr(space + 1);
  modifier.erase(0, modifier.find_first_not_of(' '));
  if (modifier == "undef") {
    header.undef = true;
  } else if (modifier == "partial") {
    c.fail("'" + keyword + "' (values for some elements only) is not supported");
  } else {
    c.fail("unknown block '" + keyword.substr(0, 40) + "'");
  }
  return header;
}

/// The marker an "undef" block gives for values that are not defined.
struct Undefined {
  bool present = false;
  float marker = 0.0f;
};

Undefined readUndefined(Cursor& c, const BlockHeader& header) {
  if (!header.undef) return {};
  return {true, c.readFloat("undef value")};
}

/// Reads `count` tuples of `components` values, component by component (all x, then all y, then
/// all z), into `values` from tuple `first` on; values equal to the undef marker become NaN.
void readTuples(Cursor& c, std::vector<float>& values, std::uint64_t first, std::uint64_t count, int components,
                Undefined undef, const std::string& what) {
  c.requireValues(count * static_cast<std::uint64_t>(components), what);
  const auto stride = static_cast<std::size_t>(components);
  for (std::size_t component = 0; component < stride; ++component)
    for (std::uint64_t i = 0; i < count; ++i) {
      float v = c.readFloat(what);
      if (undef.present && v == undef.marker) v = std::numeric_limits<float>::quiet_NaN();
      values[(static_cast<std::size_t>(first + i)) * stride + component] = v;
    }
}

}  // namespace

void parseEnsightVariable(std::string_view bytes, const std::string& source, EnsightVariableKind kind,
                          const std::string& name, EnsightGeometry& geometry, MemoryEstimate& memory) {
  Cursor c(bytes, source, geometry.binary ? Cursor::Encoding::Binary : Cursor::Encoding::Ascii);
  const bool perNode = kind == EnsightVariableKind::ScalarPerNode || kind == EnsightVariableKind::VectorPerNode;
  const int components =
      kind == EnsightVariableKind::VectorPerNode || kind == EnsightVariableKind::VectorPerElement ? 3 : 1;
  // The arrays start as NaN; every value the pieces need is then checked to have been read.
  std::vector<mesh::DataArray> arrays(geometry.pieces.size());
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    const mesh::HexMesh& piece = geometry.pieces[i];
    const std::size_t tuples = perNode ? piece.nodeCount() : piece.cellCount();
    memory.add(saturatingProduct(tuples, static_cast<std::uint64_t>(components), sizeof(float)), "", name);
    arrays[i] = {name, components, std::vector<float>(tuples * static_cast<std::size_t>(components),
                                                      std::numeric_limits<float>::quiet_NaN()),
                 ScalarType::Float32};
  }
  std::unordered_map<int, std::size_t> partIndex;
  for (std::size_t i = 0; i < geometry.parts.size(); ++i) partIndex.emplace(geometry.parts[i].number, i);
  std::vector<bool> partSeen(geometry.parts.size(), false);
  // Per element: which blocks of each part have had their values.
  std::vector<std::vector<bool>> blockSeen(geometry.parts.size());
  (void)c.readDescription("description line");
  std::optional<std::string> keyword = c.readKeyword();
  while (keyword) {
    if (*keyword != "part") c.fail("expected 'part', got '" + keyword->substr(0, 40) + "'");
    const std::int32_t number = c.readPartNumber();
    const auto it = partIndex.find(number);
    if (it == partIndex.end()) c.fail("part " + std::to_string(number) + " is not in the geometry file");
    const std::size_t index = it->second;
    const EnsightPart& part = geometry.parts[index];
    if (partSeen[index]) c.fail(partName(part) + " appears twice");
    partSeen[index] = true;
    blockSeen[index].assign(part.blocks.size(), false);
    // Block indices of each type, in geometry order, and how many of them have had their values.
    std::unordered_map<std::string, std::vector<std::size_t>> blocksOfType;
    std::unordered_map<std::string, std::size_t> usedOfType;
    if (!perNode)
      for (std::size_t b = 0; b < part.blocks.size(); ++b) blocksOfType[part.blocks[b].type].push_back(b);
    keyword = c.readKeyword();
    if (perNode) {
      if (keyword && keyword->starts_with("block"))
        c.fail(partName(part) + ": structured values ('block') are not supported");
      if (!keyword || !keyword->starts_with("coordinates"))
        c.fail("expected 'coordinates' in " + partName(part) + ", got '" + (keyword ? keyword->substr(0, 40) : "end of file") + "'");
      const BlockHeader header = blockHeader(c, *keyword);
      if (header.type != "coordinates") c.fail("unknown block '" + keyword->substr(0, 40) + "'");
      const Undefined undef = readUndefined(c, header);
      if (part.piece < 0) {
        c.skipValues(part.nodes * static_cast<std::uint64_t>(components), "values of a skipped part");
      } else {
        readTuples(c, arrays[static_cast<std::size_t>(part.piece)].values, 0, part.nodes, components, undef,
                   "values of " + partName(part));
      }
      keyword = c.readKeyword();
      continue;
    }
    while (keyword && *keyword != "part") {
      const BlockHeader header = blockHeader(c, *keyword);
      // Blocks of one type are matched in geometry order.
      const auto ofType = blocksOfType.find(header.type);
      std::size_t& used = usedOfType[header.type];
      if (ofType == blocksOfType.end() || used == ofType->second.size())
        c.fail(partName(part) + " has no " + (ofType != blocksOfType.end() ? "further " : "") + "'" +
               header.type.substr(0, 40) + "' block in the geometry file");
      const std::size_t b = ofType->second[used++];
      blockSeen[index][b] = true;
      const EnsightPart::Block& block = part.blocks[b];
      const Undefined undef = readUndefined(c, header);
      if (part.piece >= 0 && block.type == "hexa8") {
        readTuples(c, arrays[static_cast<std::size_t>(part.piece)].values, block.firstCell, block.count, components,
                   undef, "hexa8 values of " + partName(part));
      } else {
        c.skipValues(block.count * static_cast<std::uint64_t>(components), block.type + " values");
      }
      keyword = c.readKeyword();
    }
  }
  for (std::size_t i = 0; i < geometry.parts.size(); ++i) {
    const EnsightPart& part = geometry.parts[i];
    if (part.piece < 0) continue;
    if (!partSeen[i]) throwInputError(source, "", "no values for " + partName(part) + " (a part of the mesh)");
    if (perNode) continue;
    for (std::size_t b = 0; b < part.blocks.size(); ++b)
      if (part.blocks[b].type == "hexa8" && part.blocks[b].count > 0 && !blockSeen[i][b])
        throwInputError(source, "", "no values for the hexa8 elements of " + partName(part));
  }
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    mesh::FieldSet& set = perNode ? geometry.pieces[i].pointData : geometry.pieces[i].cellData;
    set.add(std::move(arrays[i]));
  }
}

mesh::HexMesh mergeEnsightPieces(EnsightGeometry geometry, const std::string& source) {
  if (geometry.pieces.empty()) return {};
  return mesh::mergeSharedNodes(std::move(geometry.pieces), source);
}

}  // namespace vrf::io
