#include "vrf/io/vtk_legacy_reader.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <map>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "legacy_cursor.h"
#include "legacy_structured.h"
#include "vrf/core/error.h"
#include "vrf/core/huge_pages.h"
#include "vrf/core/parallel.h"
#include "vrf/mesh/mesh_builder.h"
#include "vrf/mesh/vtk_cell_type.h"

namespace vrf::io {
namespace {

using legacy::Cursor;
using legacy::equalsIgnoreCase;
using legacy::LegacyType;

/// Most components an array may declare (VTK writes at most 9; FIELD arrays may hold more).
constexpr std::int64_t kMaxComponents = 1 << 16;

/// Cells as offsets into one connectivity array: both CELLS layouts end up here.
struct CellBlock {
  std::vector<std::int64_t> offsets;  ///< cells + 1 entries, offsets.front() == 0.
  std::vector<std::int64_t> connectivity;
  std::uint64_t cells() const { return offsets.empty() ? 0 : offsets.size() - 1; }
};

/// Nodes of a hexahedron, and its VTK type code: the layout the fast paths below read.
constexpr std::uint64_t kHexNodes = 8;
constexpr int kHexahedron = static_cast<int>(mesh::VtkCellType::Hexahedron);

/// The value of an N-byte big-endian integer, or -1 for an unsigned one past int64 (no count or
/// node id of a readable mesh is negative, so -1 reads as "not regular").
template <std::size_t N, bool Signed>
std::int64_t loadInteger(const unsigned char* p) {
  const std::uint64_t raw = legacy::loadBigEndian<N>(p);
  if constexpr (Signed) {
    if constexpr (N == 8) return static_cast<std::int64_t>(raw);
    // Sign-extend from N bytes.
    constexpr unsigned kShift = 64 - 8 * N;
    return static_cast<std::int64_t>(raw << kShift) >> kShift;
  } else {
    return raw > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) ? -1 : static_cast<std::int64_t>(raw);
  }
}

/// True if keep(i, value) holds for the value of every integer i of a BINARY block of `type`,
/// checked in parallel chunks (keep may also store the value: each i is visited once). Each
/// chunk's bytes are handed back to the cursor's mapping once read, so a block of 10^8 ids is
/// never resident whole.
template <class Keep>
bool everyInteger(const Cursor& cursor, const LegacyType& type, std::string_view block, const Keep& keep) {
  std::atomic<bool> regular = true;
  const auto* bytes = reinterpret_cast<const unsigned char*>(block.data());
  const auto run = [&](auto load, std::size_t size) {
    parallelForChunks(block.size() / size, std::size_t{1} << 16, [&](std::size_t begin, std::size_t end) {
      if (!regular.load(std::memory_order_relaxed)) return;
      for (std::size_t i = begin; i < end; ++i)
        if (!keep(i, load(bytes + i * size))) {
          regular.store(false, std::memory_order_relaxed);
          return;
        }
      cursor.release(block.substr(begin * size, (end - begin) * size));
    });
  };
  switch (type.type) {
    case ScalarType::Int8: run(loadInteger<1, true>, 1); break;
    case ScalarType::UInt8: run(loadInteger<1, false>, 1); break;
    case ScalarType::Int16: run(loadInteger<2, true>, 2); break;
    case ScalarType::UInt16: run(loadInteger<2, false>, 2); break;
    case ScalarType::Int32: run(loadInteger<4, true>, 4); break;
    case ScalarType::UInt32: run(loadInteger<4, false>, 4); break;
    case ScalarType::Int64: run(loadInteger<8, true>, 8); break;
    case ScalarType::UInt64: run(loadInteger<8, false>, 8); break;
    default: return false;  // floating or bit: not node ids
  }
  return regular.load();
}

/// Which attribute section is being read.
enum class Section { None, Point, Cell };

const char* sectionName(Section section) { return section == Section::Point ? "POINT_DATA" : "CELL_DATA"; }

bool isStringType(std::string_view name) {
  return equalsIgnoreCase(name, "string") || equalsIgnoreCase(name, "utf8_string");
}

/// Expands VTK's symmetric TENSORS6 order (xx yy zz xy yz xz) to 9 row-major components.
std::vector<float> expandSymmetricTensors(const std::vector<float>& six) {
  static constexpr std::array<std::size_t, 9> kFrom{0, 3, 5, 3, 1, 4, 5, 4, 2};
  std::vector<float> nine(six.size() / 6 * 9);
  for (std::size_t t = 0; t < six.size() / 6; ++t)
    for (std::size_t c = 0; c < 9; ++c) nine[t * 9 + c] = six[t * 6 + kFrom[c]];
  return nine;
}

/// Parses the whole file into points, cells and arrays, then hands them to MeshBuilder.
class LegacyParser {
 public:
  LegacyParser(std::string_view bytes, const std::string& source, std::uint64_t memoryBudgetBytes,
               const MappedFile* mapping)
      : cursor_(bytes, source, false, mapping), source_(source), memory_(memoryBudgetBytes, source) {
    // The file's bytes are held while it is parsed; the points are held twice while converted.
    memory_.add(bytes.size(), "", "the file");
    cursor_.setMemoryEstimate(&memory_);
  }

  mesh::HexMesh parse(bool* isBinary) {
    readHeader();
    if (isBinary) *isBinary = cursor_.binary();
    while (const std::optional<std::string_view> keyword = cursor_.nextToken()) readKeyword(*keyword);
    return build();
  }

 private:
  void readHeader() {
    const std::optional<std::string_view> first = cursor_.readLine();
    constexpr std::string_view kMagic = "# vtk DataFile Version";
    if (!first || first->size() < kMagic.size() || !equalsIgnoreCase(first->substr(0, kMagic.size()), kMagic))
      cursor_.failAtLine(0, "not a VTK legacy file: the first line must start with '# vtk DataFile Version'");
    if (!cursor_.readLine()) cursor_.failAtLine(cursor_.position(), "unexpected end of file, expected the title line");
    const std::string_view format = cursor_.requireToken("ASCII or BINARY");
    if (equalsIgnoreCase(format, "BINARY"))
      cursor_.setBinary(true);
    else if (!equalsIgnoreCase(format, "ASCII"))
      cursor_.fail("the file type must be ASCII or BINARY, got '" + std::string(format) + "'");
    if (!equalsIgnoreCase(cursor_.requireToken("DATASET"), "DATASET"))
      cursor_.fail("expected DATASET after the file type");
    const std::string_view dataset = cursor_.requireToken("the DATASET type");
    const std::optional<legacy::Dataset> kind = legacy::parseDataset(dataset);
    if (!kind)
      cursor_.fail("unsupported DATASET '" + std::string(dataset) +
                   "' (vrf reads UNSTRUCTURED_GRID, STRUCTURED_GRID, RECTILINEAR_GRID and STRUCTURED_POINTS)");
    if (*kind != legacy::Dataset::UnstructuredGrid) structured_.emplace(*kind, source_);
  }

  void readKeyword(std::string_view keyword) {
    if (equalsIgnoreCase(keyword, "POINT_DATA") || equalsIgnoreCase(keyword, "CELL_DATA")) {
      startSection(equalsIgnoreCase(keyword, "POINT_DATA") ? Section::Point : Section::Cell);
    } else if (section_ == Section::None) {
      readGeometryKeyword(keyword);
    } else if (!readAttribute(keyword)) {
      cursor_.fail("unknown keyword '" + std::string(keyword) + "' in " + sectionName(section_));
    }
  }

  void readGeometryKeyword(std::string_view keyword) {
    if (structured_) {
      if (structured_->readKeyword(keyword, cursor_)) {
        skipMetadata(1);  // VTK 8+ writes METADATA after the coordinate arrays
        return;
      }
      const bool points = equalsIgnoreCase(keyword, "POINTS") && structured_->storesPoints();
      if (!points && !equalsIgnoreCase(keyword, "FIELD"))
        cursor_.fail("unknown keyword '" + std::string(keyword) + "' in this structured DATASET (expected " +
                     structured_->keywords() + ")");
    }
    if (equalsIgnoreCase(keyword, "POINTS")) {
      readPoints();
    } else if (equalsIgnoreCase(keyword, "CELLS")) {
      readCells();
    } else if (equalsIgnoreCase(keyword, "CELL_TYPES")) {
      readCellTypes();
    } else if (equalsIgnoreCase(keyword, "FIELD")) {
      readField(Section::None, 0);  // dataset field data (TIME, CYCLE, ...): parsed and dropped
    } else {
      cursor_.fail("unknown keyword '" + std::string(keyword) +
                   "' in UNSTRUCTURED_GRID (expected POINTS, CELLS, CELL_TYPES, FIELD, POINT_DATA or CELL_DATA)");
    }
  }

  // ---- geometry ----------------------------------------------------------------------------

  void readPoints() {
    if (havePoints_) cursor_.fail("second POINTS section");
    const std::uint64_t count = cursor_.readCount("POINTS count");
    const LegacyType type = readType("POINTS");
    const std::uint64_t values = checkedProduct(count, 3);
    // Decoded straight into the points (Vec3f is three packed floats), sized only once the
    // count has been checked against the file and the budget: no second copy.
    static_assert(sizeof(Vec3f) == 3 * sizeof(float));
    cursor_.readValuesInto<float>(
        type, values,
        [&](std::size_t n) {
          resizeInHugePages(points_, n / 3);
          return std::span<float>(points_.data()->data(), n);
        },
        "POINTS");
    skipMetadata(3);
    havePoints_ = true;
  }

  void readCells() {
    if (haveCells_) cursor_.fail("second CELLS section");
    cellsPos_ = cursor_.lastTokenStart();
    const std::uint64_t first = cursor_.readCount("CELLS count");
    const std::uint64_t second = cursor_.readCount("CELLS size");
    // The 5.1 layout announces itself with an OFFSETS array; earlier files hold "k id..." records.
    if (cursor_.peekKeyword("OFFSETS")) {
      if (!readRegularOffsetHexahedra(first, second)) readOffsetCells(first, second);
    } else if (first > 0 || second > 0) {
      if (!readRegularClassicHexahedra(first, second)) readClassicCells(first, second);
    }
    haveCells_ = true;
    checkCellTypeCount();
  }

  void readClassicCells(std::uint64_t cells, std::uint64_t size) {
    static constexpr LegacyType kInt32{ScalarType::Int32, 4, false};
    // Every record holds at least its node count, so `cells` can never exceed `size`.
    if (cells > size)
      cursor_.failAtLine(cellsPos_, "CELLS declares " + std::to_string(cells) + " cells in only " +
                                        std::to_string(size) + " values");
    std::vector<std::int64_t> stream = cursor_.readValues<std::int64_t>(kInt32, size, "CELLS");
    // Squeeze the node counts out in place: the write position never passes the read position.
    cells_.offsets.assign(static_cast<std::size_t>(cells) + 1, 0);
    std::size_t read = 0;
    std::size_t write = 0;
    for (std::size_t cell = 0; cell < cells; ++cell) {
      if (read >= stream.size())
        cursor_.failAtLine(cellsPos_, "CELLS size " + std::to_string(size) + " ends inside cell " +
                                          std::to_string(cell) + " of " + std::to_string(cells));
      const std::int64_t nodes = stream[read];
      if (nodes < 0 || static_cast<std::uint64_t>(nodes) > stream.size() - read - 1)
        cursor_.failAtLine(cellsPos_, "cell " + std::to_string(cell) + " declares " + std::to_string(nodes) +
                                          " nodes, which runs past the CELLS size " + std::to_string(size));
      ++read;
      for (std::int64_t k = 0; k < nodes; ++k) stream[write++] = stream[read++];
      cells_.offsets[cell + 1] = static_cast<std::int64_t>(write);
    }
    if (read != stream.size())
      cursor_.failAtLine(cellsPos_, "CELLS size " + std::to_string(size) + " does not match its " +
                                        std::to_string(cells) + " records, which hold " + std::to_string(read) +
                                        " values");
    stream.resize(write);
    cells_.connectivity = std::move(stream);
  }

  void readOffsetCells(std::uint64_t offsetCount, std::uint64_t connectivityCount) {
    cursor_.requireToken("OFFSETS");
    const LegacyType offsetType = readIntegerType("OFFSETS");
    cells_.offsets = cursor_.readValues<std::int64_t>(offsetType, offsetCount, "OFFSETS");
    skipMetadata(1);
    if (!equalsIgnoreCase(cursor_.requireToken("CONNECTIVITY"), "CONNECTIVITY"))
      cursor_.fail("expected CONNECTIVITY after the OFFSETS array");
    const LegacyType connectivityType = readIntegerType("CONNECTIVITY");
    cells_.connectivity = cursor_.readValues<std::int64_t>(connectivityType, connectivityCount, "CONNECTIVITY");
    skipMetadata(1);
    if (cells_.offsets.empty()) {
      if (!cells_.connectivity.empty())
        cursor_.failAtLine(cellsPos_, "CONNECTIVITY holds values but there are no OFFSETS");
      return;
    }
    if (cells_.offsets.front() != 0)
      cursor_.failAtLine(cellsPos_, "the first offset is " + std::to_string(cells_.offsets.front()) + ", not 0");
    for (std::size_t i = 1; i < cells_.offsets.size(); ++i)
      if (cells_.offsets[i] < cells_.offsets[i - 1])
        cursor_.failAtLine(cellsPos_, "OFFSETS decrease at entry " + std::to_string(i) + " (" +
                                          std::to_string(cells_.offsets[i - 1]) + " then " +
                                          std::to_string(cells_.offsets[i]) + ")");
    if (static_cast<std::uint64_t>(cells_.offsets.back()) != connectivityCount)
      cursor_.failAtLine(cellsPos_, "the last offset " + std::to_string(cells_.offsets.back()) +
                                        " does not match the CONNECTIVITY size " + std::to_string(connectivityCount));
  }

  // ---- fast paths: BINARY hexahedra -----------------------------------------------------------
  // A large mesh is nearly always hexahedra only, in one of two regular layouts. These read it
  // straight into hexes_ (32 bytes per cell, checked against the points), in parallel, instead
  // of int64 copies of the whole CELLS block (72 bytes per cell) and one addCell per cell. They
  // return false, with the read position and the charges as they were, on anything else or on
  // any defect: the general path then reads the block and reports the first problem, so
  // messages do not depend on them.

  /// 5.1 layout: OFFSETS 0, 8, 16, ... and CONNECTIVITY of 8 ids per cell.
  bool readRegularOffsetHexahedra(std::uint64_t offsetCount, std::uint64_t connectivityCount) {
    if (!cursor_.binary() || !havePoints_ || offsetCount < 2 || connectivityCount / kHexNodes != offsetCount - 1 ||
        connectivityCount % kHexNodes != 0)
      return false;
    const std::size_t restart = cursor_.position();
    const MemoryEstimate charged = memory_;
    try {
      cursor_.requireToken("OFFSETS");
      const LegacyType offsetType = readIntegerType("OFFSETS");
      const std::string_view offsets = cursor_.readBinaryBlock(offsetType, offsetCount, "OFFSETS");
      if (everyInteger(cursor_, offsetType, offsets, [](std::size_t i, std::int64_t value) {
            return value == static_cast<std::int64_t>(kHexNodes * i);
          })) {
        skipMetadata(1);
        if (equalsIgnoreCase(cursor_.requireToken("CONNECTIVITY"), "CONNECTIVITY")) {
          const LegacyType idType = readIntegerType("CONNECTIVITY");
          const std::string_view ids = cursor_.readBinaryBlock(idType, connectivityCount, "CONNECTIVITY");
          if (readHexIds(idType, ids, offsetCount - 1)) {
            skipMetadata(1);
            return true;
          }
        }
      }
    } catch (const InputError&) {
    }
    return giveUp(restart, charged);
  }

  /// Classic layout: records "8 id0 ... id7" as int32.
  bool readRegularClassicHexahedra(std::uint64_t cells, std::uint64_t size) {
    static constexpr LegacyType kInt32{ScalarType::Int32, 4, false};
    if (!cursor_.binary() || !havePoints_ || cells == 0 || size / (kHexNodes + 1) != cells ||
        size % (kHexNodes + 1) != 0)
      return false;
    const std::size_t restart = cursor_.position();
    const MemoryEstimate charged = memory_;
    try {
      const std::string_view records = cursor_.readBinaryBlock(kInt32, size, "CELLS");
      cursor_.charge(saturatingProduct(cells, sizeof(mesh::Hex)), cellsPos_, "CELLS");
      resizeInHugePages(hexes_, static_cast<std::size_t>(cells));
      const std::int64_t pointCount = static_cast<std::int64_t>(points_.size());
      if (everyInteger(cursor_, kInt32, records, [&](std::size_t i, std::int64_t value) {
            const std::size_t cell = i / (kHexNodes + 1);
            const std::size_t slot = i % (kHexNodes + 1);
            if (slot == 0) return value == static_cast<std::int64_t>(kHexNodes);
            if (value < 0 || value >= pointCount) return false;
            hexes_[cell][slot - 1] = static_cast<mesh::NodeId>(value);
            return true;
          }))
        return true;
    } catch (const InputError&) {
    }
    return giveUp(restart, charged);
  }

  /// Decodes `cells` x 8 node ids into hexes_, each checked against the points.
  bool readHexIds(const LegacyType& type, std::string_view ids, std::uint64_t cells) {
    cursor_.charge(saturatingProduct(cells, sizeof(mesh::Hex)), cellsPos_, "CONNECTIVITY");
    resizeInHugePages(hexes_, static_cast<std::size_t>(cells));
    const std::int64_t pointCount = static_cast<std::int64_t>(points_.size());
    return everyInteger(cursor_, type, ids, [&](std::size_t i, std::int64_t value) {
      if (value < 0 || value >= pointCount) return false;
      hexes_[i / kHexNodes][i % kHexNodes] = static_cast<mesh::NodeId>(value);
      return true;
    });
  }

  /// A fast path's way out: nothing kept, nothing charged, the block to be read again.
  bool giveUp(std::size_t restart, const MemoryEstimate& charged) {
    std::vector<mesh::Hex>().swap(hexes_);
    memory_ = charged;
    cursor_.rewind(restart);
    return false;
  }

  /// hexes_ as the general path's offsets and connectivity (a file whose CELL_TYPES turned out
  /// not to be all hexahedra: voxels, say, which the builder reorders).
  void expandHexes() {
    cells_.offsets.resize(hexes_.size() + 1);
    cells_.connectivity.resize(hexes_.size() * kHexNodes);
    for (std::size_t cell = 0; cell <= hexes_.size(); ++cell)
      cells_.offsets[cell] = static_cast<std::int64_t>(cell * kHexNodes);
    for (std::size_t cell = 0; cell < hexes_.size(); ++cell)
      for (std::size_t k = 0; k < kHexNodes; ++k) cells_.connectivity[cell * kHexNodes + k] = hexes_[cell][k];
    std::vector<mesh::Hex>().swap(hexes_);
  }

  void readCellTypes() {
    static constexpr LegacyType kInt32{ScalarType::Int32, 4, false};
    if (haveCellTypes_) cursor_.fail("second CELL_TYPES section");
    cellTypesPos_ = cursor_.lastTokenStart();
    const std::uint64_t count = cursor_.readCount("CELL_TYPES count");
    const std::vector<std::int64_t> codes = cursor_.readValues<std::int64_t>(kInt32, count, "CELL_TYPES");
    cellTypes_.resize(codes.size());
    for (std::size_t i = 0; i < codes.size(); ++i) {
      if (codes[i] < 0 || codes[i] > 255)
        cursor_.failAtLine(cellTypesPos_, "cell " + std::to_string(i) + " has type " + std::to_string(codes[i]) +
                                              ", which is not a VTK cell type code (0..255)");
      cellTypes_[i] = static_cast<std::uint8_t>(codes[i]);
    }
    haveCellTypes_ = true;
    checkCellTypeCount();
  }

  void checkCellTypeCount() const {
    if (haveCells_ && haveCellTypes_ && declaredCells() != cellTypes_.size())
      cursor_.failAtLine(cellTypesPos_, "CELL_TYPES declares " + std::to_string(cellTypes_.size()) +
                                            " cells but CELLS declares " + std::to_string(declaredCells()));
  }

  /// Cells the CELLS section declared, whichever path read it.
  std::uint64_t declaredCells() const { return hexes_.empty() ? cells_.cells() : hexes_.size(); }

  std::uint64_t cellCount() const { return haveCells_ ? declaredCells() : cellTypes_.size(); }

  // ---- attributes --------------------------------------------------------------------------

  void startSection(Section section) {
    const bool point = section == Section::Point;
    const std::uint64_t count = cursor_.readCount(std::string(sectionName(section)) + " count");
    if (structured_ && !structured_->haveDimensions())
      cursor_.fail(std::string(sectionName(section)) + " before DIMENSIONS");
    if (point && !havePoints_ && !structured_) cursor_.fail("POINT_DATA before POINTS");
    const std::uint64_t expected = structured_ ? (point ? structured_->nodeCount() : structured_->cellCount())
                                               : point ? points_.size() : cellCount();
    if (count != expected)
      cursor_.fail(std::string(sectionName(section)) + " " + std::to_string(count) + " does not match the " +
                   std::to_string(expected) + (point ? " points" : " cells"));
    section_ = section;
    sectionTuples_ = count;
  }

  /// Reads one attribute of the current section; false if `keyword` is not one.
  bool readAttribute(std::string_view keyword) {
    declaredAt_ = cursor_.lastTokenStart();  // the keyword: where a duplicate's message points
    const auto is = [&](std::string_view name) { return equalsIgnoreCase(keyword, name); };
    if (is("SCALARS")) {
      readScalars();
    } else if (is("VECTORS") || is("NORMALS")) {
      readAttributeArray(keyword, 3, false);
    } else if (is("TENSORS")) {
      readAttributeArray(keyword, 9, false);
    } else if (is("TENSORS6")) {
      readAttributeArray(keyword, 6, true);
    } else if (is("GLOBAL_IDS") || is("PEDIGREE_IDS") || is("EDGE_FLAGS")) {
      readAttributeArray(keyword, 1, false);
    } else if (is("TEXTURE_COORDINATES")) {
      const std::string name = legacy::decodeName(cursor_.requireToken("TEXTURE_COORDINATES name"));
      const auto dim = static_cast<int>(cursor_.readInteger("TEXTURE_COORDINATES dimension", 1, 3));
      readArrayData(name, dim, readType("TEXTURE_COORDINATES"), false, section_, sectionTuples_);
    } else if (is("COLOR_SCALARS")) {
      skipColorScalars();
    } else if (is("LOOKUP_TABLE")) {
      skipLookupTable();
    } else if (is("FIELD")) {
      readField(section_, sectionTuples_);
    } else {
      return false;
    }
    return true;
  }

  void readScalars() {
    const std::string name = legacy::decodeName(cursor_.requireToken("SCALARS name"));
    const LegacyType type = readType("SCALARS");
    int components = 1;
    bool lookupTable = false;
    if (const std::optional<std::string_view> token = cursor_.tokenOnLine()) {
      if (equalsIgnoreCase(*token, "LOOKUP_TABLE"))
        lookupTable = true;
      else
        components = static_cast<int>(cursor_.parseInteger(*token, "SCALARS component count", 1, kMaxComponents));
    }
    // VTK requires "LOOKUP_TABLE name" here; accept its absence as other readers do.
    if (!lookupTable && cursor_.peekKeyword("LOOKUP_TABLE")) {
      cursor_.nextToken();
      lookupTable = true;
    }
    if (lookupTable) cursor_.requireToken("the LOOKUP_TABLE name");
    readArrayData(name, components, type, false, section_, sectionTuples_);
  }

  void readAttributeArray(std::string_view keyword, int components, bool symmetricTensor) {
    const std::string name = legacy::decodeName(cursor_.requireToken(std::string(keyword) + " name"));
    const std::string_view typeName = cursor_.requireToken(std::string(keyword) + " type");
    if (isStringType(typeName)) {  // PEDIGREE_IDS may be strings: nothing vrf can render
      cursor_.skipStrings(sectionTuples_, keyword);
      skipMetadata(1);
      noteSkipped(name, section_, typeName);
      return;
    }
    readArrayData(name, components, typeFromName(typeName, keyword), symmetricTensor, section_, sectionTuples_);
  }

  /// Reads `tuples` x `components` values and stores them in `section` (dropped for None).
  void readArrayData(const std::string& name, int components, const LegacyType& type, bool symmetricTensor,
                     Section section, std::uint64_t tuples) {
    const std::string what = "array '" + name + "'";
    const std::uint64_t count = checkedProduct(tuples, static_cast<std::uint64_t>(components));
    if (section != Section::None) {
      // Checked before the values are read: a duplicate costs nothing to find.
      const std::size_t place = declaredAt_;
      std::map<std::string, std::size_t>& seen = section == Section::Point ? pointArrayPlaces_ : cellArrayPlaces_;
      if (const auto earlier = seen.find(name); earlier != seen.end())
        cursor_.failAtLine(place, std::string(sectionName(section)) + " array '" + name + "' is defined twice (" +
                                      cursor_.linePlace(earlier->second) + " and " + cursor_.linePlace(place) +
                                      "): rename one");
      seen.emplace(name, place);
    }
    if (section == Section::Point && name == "GlobalNodeIds" && components == 1 && !isFloating(type.type)) {
      globalNodeIds_ = cursor_.readValues<std::int64_t>(type, count, what);
      skipMetadata(components);
      return;
    }
    std::vector<float> values = cursor_.readValues<float>(type, count, what);
    skipMetadata(components);
    if (section == Section::None) return;
    mesh::DataArray array;
    array.name = name;
    array.components = symmetricTensor ? 9 : components;
    array.values = symmetricTensor ? expandSymmetricTensors(values) : std::move(values);
    array.sourceType = type.type;
    (section == Section::Point ? pointData_ : cellData_).add(std::move(array));
  }

  /// FIELD name n, then n arrays "name components tuples type" (or "NULL_ARRAY").
  void readField(Section section, std::uint64_t tuples) {
    cursor_.requireToken("FIELD name");
    const std::uint64_t arrays = cursor_.readCount("FIELD array count");
    for (std::uint64_t i = 0; i < arrays; ++i) {
      const std::string_view token = cursor_.requireToken("a FIELD array name");
      if (token == "NULL_ARRAY") continue;  // VTK writes this for arrays it could not write
      const std::string name = legacy::decodeName(token);
      const auto components = static_cast<int>(cursor_.readInteger("FIELD array component count", 1, kMaxComponents));
      const std::uint64_t arrayTuples = cursor_.readCount("FIELD array tuple count");
      const std::string_view typeName = cursor_.requireToken("FIELD array type");
      if (section != Section::None && arrayTuples != tuples)
        cursor_.fail("FIELD array '" + name + "' has " + std::to_string(arrayTuples) + " tuples but " +
                     sectionName(section) + " has " + std::to_string(tuples));
      if (isStringType(typeName)) {
        cursor_.skipStrings(checkedProduct(arrayTuples, static_cast<std::uint64_t>(components)), name);
        skipMetadata(components);
        noteSkipped(name, section, typeName);
        continue;
      }
      // A type vrf does not know can be stepped over in ASCII, one token per value; in BINARY
      // its width is unknown, so the rest of the file cannot be found (an error, as before).
      if (!legacy::parseLegacyType(typeName) && !cursor_.binary()) {
        const std::uint64_t values = checkedProduct(arrayTuples, static_cast<std::uint64_t>(components));
        for (std::uint64_t v = 0; v < values; ++v)
          if (!cursor_.nextToken())
            cursor_.fail("unexpected end of file in the values of FIELD array '" + name + "' (" +
                         std::to_string(v) + " of " + std::to_string(values) + ")");
        skipMetadata(components);
        noteSkipped(name, section, typeName);
        continue;
      }
      declaredAt_ = cursor_.lastTokenStart();  // the array's own line
      readArrayData(name, components, typeFromName(typeName, "FIELD array '" + name + "'"), false, section,
                    arrayTuples);
    }
  }

  /// Remembers an array of a type vrf does not read (mesh/skipped_array.h).
  void noteSkipped(const std::string& name, Section section, std::string_view typeName) {
    if (section != Section::None) skipped_.push_back({name, section == Section::Point, std::string(typeName)});
  }

  void skipColorScalars() {
    cursor_.requireToken("COLOR_SCALARS name");
    const std::uint64_t components = static_cast<std::uint64_t>(cursor_.readInteger("COLOR_SCALARS size", 1, 16));
    // Stored as floats in ASCII and as unsigned bytes in BINARY; colours are not rendered.
    const LegacyType type = cursor_.binary() ? LegacyType{ScalarType::UInt8, 1, false} : LegacyType{};
    cursor_.readValues<float>(type, checkedProduct(sectionTuples_, components), "COLOR_SCALARS");
    skipMetadata(static_cast<int>(components));
  }

  void skipLookupTable() {
    cursor_.requireToken("LOOKUP_TABLE name");
    const std::uint64_t entries = cursor_.readCount("LOOKUP_TABLE size");
    const LegacyType type = cursor_.binary() ? LegacyType{ScalarType::UInt8, 1, false} : LegacyType{};
    cursor_.readValues<float>(type, checkedProduct(entries, 4), "LOOKUP_TABLE");
  }

  /// Skips a METADATA block (COMPONENT_NAMES, INFORMATION keys) that VTK 8+ writes after an
  /// array. It ends at a blank line; component names take one line each and may be blank.
  void skipMetadata(int components) {
    if (!cursor_.peekKeyword("METADATA")) return;
    cursor_.nextToken();
    cursor_.readLine();  // the rest of the METADATA line
    while (const std::optional<std::string_view> line = cursor_.readLine()) {
      const std::size_t first = line->find_first_not_of(" \t\r");
      if (first == std::string_view::npos) return;
      const std::string_view text = line->substr(first);
      constexpr std::string_view kNames = "COMPONENT_NAMES";
      if (text.size() >= kNames.size() && equalsIgnoreCase(text.substr(0, kNames.size()), kNames))
        for (int i = 0; i < components; ++i)
          if (!cursor_.readLine())
            cursor_.failAtLine(cursor_.position(), "unexpected end of file in METADATA COMPONENT_NAMES");
      // INFORMATION headers, their NAME/DATA lines and anything else VTK does not know are skipped.
    }
  }

  // ---- helpers -----------------------------------------------------------------------------

  LegacyType readType(std::string_view what) {
    return typeFromName(cursor_.requireToken(std::string(what) + " type"), what);
  }

  LegacyType typeFromName(std::string_view name, std::string_view what) const {
    const std::optional<LegacyType> type = legacy::parseLegacyType(name);
    if (!type)
      cursor_.fail(std::string(what) + ": unknown data type '" + std::string(name) +
                   "' (expected float, double, int, vtktypeint64, ...)");
    return *type;
  }

  LegacyType readIntegerType(std::string_view what) {
    const LegacyType type = readType(what);
    if (isFloating(type.type))
      cursor_.fail(std::string(what) + " must have an integer type, got '" +
                   std::string(xmlName(type.type)) + "'");
    return type;
  }

  std::uint64_t checkedProduct(std::uint64_t a, std::uint64_t b) const {
    if (b != 0 && a > std::numeric_limits<std::uint64_t>::max() / b)
      cursor_.fail("count " + std::to_string(a) + " x " + std::to_string(b) + " is too large");
    return a * b;
  }

  mesh::HexMesh build() {
    if (structured_)
      return structured_->build(std::move(points_), std::move(pointData_), std::move(cellData_), cursor_, source_,
                                memory_);
    const std::size_t end = cursor_.position();
    if (!havePoints_) cursor_.failAtLine(end, "missing POINTS section");
    if (haveCells_ && !haveCellTypes_)
      cursor_.failAtLine(cellsPos_, "missing CELL_TYPES section for the " + std::to_string(declaredCells()) +
                                        " cells declared here");
    if (haveCellTypes_ && !haveCells_)
      cursor_.failAtLine(cellTypesPos_, "missing CELLS section for the " + std::to_string(cellTypes_.size()) +
                                            " cell types declared here");
    mesh::MeshBuilder builder(source_);
    builder.setPoints(std::move(points_));
    if (!hexes_.empty()) {
      if (std::all_of(cellTypes_.begin(), cellTypes_.end(), [](std::uint8_t type) { return type == kHexahedron; }))
        builder.setHexahedra(std::move(hexes_));
      else
        expandHexes();
    }
    builder.reserveCells(cells_.cells());
    const std::span<const std::int64_t> ids(cells_.connectivity);
    for (std::size_t cell = 0; cell < cells_.cells(); ++cell) {
      const auto begin = static_cast<std::size_t>(cells_.offsets[cell]);
      const auto size = static_cast<std::size_t>(cells_.offsets[cell + 1]) - begin;
      builder.addCell(cell, cellTypes_[cell], ids.subspan(begin, size));
    }
    builder.pointData() = std::move(pointData_);
    builder.cellData() = std::move(cellData_);
    builder.globalNodeIds() = std::move(globalNodeIds_);
    mesh::HexMesh mesh = builder.finish();
    mesh.skippedArrays = std::move(skipped_);
    return mesh;
  }

  Cursor cursor_;
  std::string source_;
  /// The geometry of a STRUCTURED_GRID, RECTILINEAR_GRID or STRUCTURED_POINTS dataset.
  std::optional<legacy::StructuredGeometry> structured_;
  Section section_ = Section::None;
  std::uint64_t sectionTuples_ = 0;
  std::vector<Vec3f> points_;
  bool havePoints_ = false;
  CellBlock cells_;
  std::vector<mesh::Hex> hexes_;  ///< The fast paths' cells (then cells_ stays empty).
  bool haveCells_ = false;
  std::size_t cellsPos_ = 0;
  std::vector<std::uint8_t> cellTypes_;
  bool haveCellTypes_ = false;
  std::size_t cellTypesPos_ = 0;
  mesh::FieldSet pointData_;
  mesh::FieldSet cellData_;
  std::vector<std::int64_t> globalNodeIds_;
  std::vector<mesh::SkippedArray> skipped_;
  /// Where each array of a section was declared: a second array of one name is refused.
  std::map<std::string, std::size_t> pointArrayPlaces_;
  std::map<std::string, std::size_t> cellArrayPlaces_;
  MemoryEstimate memory_;
  std::size_t declaredAt_ = 0;  ///< Byte offset of the array declaration being read.
};

}  // namespace

mesh::HexMesh parseVtkLegacy(std::string_view bytes, const std::string& source, bool* isBinary,
                             std::uint64_t memoryBudgetBytes, const MappedFile* mapping) {
  return LegacyParser(bytes, source, memoryBudgetBytes, mapping).parse(isBinary);
}

}  // namespace vrf::io
