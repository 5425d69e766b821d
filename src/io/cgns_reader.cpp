#include "vrf/io/cgns_reader.h"

#include <cgns_io.h>
#include <cgnslib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <set>
#include <string_view>

#include "vrf/core/error.h"
#include "vrf/io/component_vectors.h"
#include "vrf/io/input_file.h"
#include "vrf/mesh/node_merge.h"

namespace vrf::io {
namespace {

/// CGNS node names are at most 32 characters (plus the terminator the library writes).
constexpr std::size_t kNameBuffer = 33;

std::string libraryMessage() {
  const char* message = cg_get_error();
  std::string text = message && *message ? message : "unknown error";
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

/// An open CGNS file; closed on every path out.
class CgnsFile {
 public:
  explicit CgnsFile(const std::filesystem::path& path) : source_(path.string()) {
    requireRegularFile(path);
    // cg_open on a file that is neither HDF5 nor ADF reports less clearly; check the type first.
    int fileType = CGIO_FILE_NONE;
    if (cgio_check_file(source_.c_str(), &fileType) != 0 || fileType == CGIO_FILE_NONE)
      throwInputError(source_, "", "not a CGNS file (neither HDF5 nor ADF)");
    if (cg_open(source_.c_str(), CG_MODE_READ, &fn_) != CG_OK) {
      fn_ = -1;
      throwInputError(source_, "", "not a readable CGNS file (" + libraryMessage() + ")");
    }
  }
  ~CgnsFile() {
    if (fn_ >= 0) cg_close(fn_);
  }
  CgnsFile(const CgnsFile&) = delete;
  CgnsFile& operator=(const CgnsFile&) = delete;

  int fn() const { return fn_; }
  const std::string& source() const { return source_; }

  void check(int status, std::string_view place, std::string_view what) const {
    if (status != CG_OK) throwInputError(source_, place, std::string(what) + " failed (" + libraryMessage() + ")");
  }

 private:
  std::string source_;
  int fn_ = -1;
};

std::string trimmed(const char* text, std::size_t length) {
  std::string s(text, std::find(text, text + length, '\0'));
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

/// The first base of cell dimension 3 (1-based), and notes for the others.
int volumeBase(const CgnsFile& file, std::vector<std::string>* notes) {
  int bases = 0;
  file.check(cg_nbases(file.fn(), &bases), "bases", "counting the bases");
  int chosen = 0;
  for (int b = 1; b <= bases; ++b) {
    char name[kNameBuffer] = {};
    int cellDim = 0, physDim = 0;
    file.check(cg_base_read(file.fn(), b, name, &cellDim, &physDim), "base " + std::to_string(b), "reading the base");
    if (cellDim == 3 && physDim == 3 && chosen == 0) {
      chosen = b;
    } else if (notes) {
      notes->push_back(file.source() + ": base '" + trimmed(name, sizeof name) + "': skipped (cell dimension " +
                       std::to_string(cellDim) + (chosen ? ", or not the first 3-D base)" : ")"));
    }
  }
  if (chosen == 0) throwInputError(file.source(), "bases", "no base of cell and physical dimension 3");
  return chosen;
}

struct TimeInfo {
  std::size_t steps = 0;  ///< 0: no BaseIterativeData.
  std::vector<double> values;
};

TimeInfo readTimes(const CgnsFile& file, int base, std::uint64_t budget) {
  TimeInfo info;
  char name[kNameBuffer] = {};
  int steps = 0;
  const int status = cg_biter_read(file.fn(), base, name, &steps);
  if (status == CG_NODE_NOT_FOUND) return info;
  file.check(status, "BaseIterativeData", "reading");
  if (steps < 0) throwInputError(file.source(), "BaseIterativeData", "declares " + std::to_string(steps) + " steps");
  info.steps = static_cast<std::size_t>(steps);
  MemoryEstimate memory(budget, file.source());
  memory.add(saturatingProduct(info.steps, sizeof(double)), "BaseIterativeData", "the time values");
  info.values.resize(info.steps);
  for (std::size_t s = 0; s < info.steps; ++s) info.values[s] = static_cast<double>(s);
  file.check(cg_goto(file.fn(), base, "BaseIterativeData_t", 1, "end"), "BaseIterativeData", "opening");
  int arrays = 0;
  file.check(cg_narrays(&arrays), "BaseIterativeData", "counting the arrays");
  for (int a = 1; a <= arrays; ++a) {
    char arrayName[kNameBuffer] = {};
    CGNS_ENUMT(DataType_t) type{};
    int dims = 0;
    std::array<cgsize_t, 12> extent{};
    file.check(cg_array_info(a, arrayName, &type, &dims, extent.data()), "BaseIterativeData", "reading an array");
    if (trimmed(arrayName, sizeof arrayName) != "TimeValues") continue;
    if (dims != 1 || extent[0] != steps || (type != CGNS_ENUMV(RealDouble) && type != CGNS_ENUMV(RealSingle)))
      throwInputError(file.source(), "BaseIterativeData/TimeValues",
                      "not " + std::to_string(steps) + " real values (one per step)");
    if (steps > 0)
      file.check(cg_array_read_as(a, CGNS_ENUMV(RealDouble), info.values.data()), "BaseIterativeData/TimeValues",
                 "reading");
  }
  return info;
}

/// The solution names a zone's ZoneIterativeData lists for `step`; nullopt-like empty flag when
/// the zone has no pointers (then every solution is read).
struct SolutionPointers {
  bool present = false;
  std::set<std::string> names;
};

SolutionPointers solutionPointers(const CgnsFile& file, int base, int zone, std::size_t step, const std::string& place,
                                  std::uint64_t budget) {
  SolutionPointers pointers;
  char name[kNameBuffer] = {};
  const int status = cg_ziter_read(file.fn(), base, zone, name);
  if (status == CG_NODE_NOT_FOUND) return pointers;
  file.check(status, place + ": ZoneIterativeData", "reading");
  file.check(cg_goto(file.fn(), base, "Zone_t", zone, "ZoneIterativeData_t", 1, "end"), place + ": ZoneIterativeData",
             "opening");
  int arrays = 0;
  file.check(cg_narrays(&arrays), place + ": ZoneIterativeData", "counting the arrays");
  for (int a = 1; a <= arrays; ++a) {
    char arrayName[kNameBuffer] = {};
    CGNS_ENUMT(DataType_t) type{};
    int dims = 0;
    std::array<cgsize_t, 12> extent{};
    file.check(cg_array_info(a, arrayName, &type, &dims, extent.data()), place + ": ZoneIterativeData",
               "reading an array");
    const std::string arrayTitle = trimmed(arrayName, sizeof arrayName);
    if (arrayTitle != "FlowSolutionPointers" && arrayTitle != "FlowSolutionVertexPointers" &&
        arrayTitle != "FlowSolutionCellPointers")
      continue;
    const std::string where = place + ": ZoneIterativeData/" + arrayTitle;
    if (type != CGNS_ENUMV(Character) || dims != 2 || extent[0] != 32 || extent[1] < 0)
      throwInputError(file.source(), where, "not a 32-character name per step");
    pointers.present = true;
    if (step >= static_cast<std::size_t>(extent[1])) continue;
    MemoryEstimate memory(budget, file.source());
    memory.require(saturatingProduct(32, static_cast<std::uint64_t>(extent[1])), where, "the names");
    std::vector<char> text(32 * static_cast<std::size_t>(extent[1]));
    file.check(cg_array_read(a, text.data()), where, "reading");
    const std::string solution = trimmed(text.data() + 32 * step, 32);
    if (!solution.empty() && solution != "Null") pointers.names.insert(solution);
  }
  return pointers;
}

/// HEXA_8 is stored; other volume elements are counted (the file is rejected); surface, line
/// and point elements are skipped.
enum class ElementKind { Hex8, Volume, Lower };

ElementKind classify(CGNS_ENUMT(ElementType_t) type) {
  switch (type) {
    case CGNS_ENUMV(HEXA_8): return ElementKind::Hex8;
    case CGNS_ENUMV(NODE): case CGNS_ENUMV(BAR_2): case CGNS_ENUMV(BAR_3): case CGNS_ENUMV(BAR_4):
    case CGNS_ENUMV(BAR_5): case CGNS_ENUMV(TRI_3): case CGNS_ENUMV(TRI_6): case CGNS_ENUMV(TRI_9):
    case CGNS_ENUMV(TRI_10): case CGNS_ENUMV(TRI_12): case CGNS_ENUMV(TRI_15): case CGNS_ENUMV(QUAD_4):
    case CGNS_ENUMV(QUAD_8): case CGNS_ENUMV(QUAD_9): case CGNS_ENUMV(QUAD_12): case CGNS_ENUMV(QUAD_16):
    case CGNS_ENUMV(QUAD_P4_16): case CGNS_ENUMV(QUAD_25): case CGNS_ENUMV(NGON_n):
      return ElementKind::Lower;
    default: return ElementKind::Volume;
  }
}

std::string typeName(CGNS_ENUMT(ElementType_t) type) {
  const int code = static_cast<int>(type);
  if (code >= 0 && code < NofValidElementTypes) return ElementTypeName[code];
  return "element type " + std::to_string(code);
}

/// One zone as a mesh piece, plus the element numbers of its hexahedra (unstructured zones: the
/// index of each cell's value in a CellCenter solution).
struct ZonePiece {
  mesh::HexMesh mesh;
  std::vector<std::int64_t> cellValueIndex;
};

struct Rejections {
  std::map<std::string, std::uint64_t> volumeTypes;
  std::uint64_t elements = 0;
  std::uint64_t hexes = 0;
};

std::vector<double> readDoubles(const CgnsFile& file, MemoryEstimate& memory, std::size_t count,
                                const std::string& place, const auto& read) {
  memory.require(saturatingProduct(count, sizeof(double)), place, "reading");
  std::vector<double> values(count);
  if (count > 0) file.check(read(values.data()), place, "reading");
  return values;
}

void readCoordinates(const CgnsFile& file, int base, int zone, const std::string& place, MemoryEstimate& memory,
                     const std::array<cgsize_t, 3>& rangeMax, int indexDims, std::size_t nodeCount,
                     mesh::HexMesh& piece) {
  memory.add(saturatingProduct(nodeCount, 3, sizeof(float)), place + ": GridCoordinates", "the node coordinates");
  piece.points.assign(nodeCount, Vec3f::Zero());
  const std::array<const char*, 3> names{"CoordinateX", "CoordinateY", "CoordinateZ"};
  std::array<cgsize_t, 3> rangeMin{1, 1, 1};
  for (int axis = 0; axis < 3; ++axis) {
    const std::string where = place + ": GridCoordinates/" + names[static_cast<std::size_t>(axis)];
    const std::vector<double> values = readDoubles(file, memory, nodeCount, where, [&](double* out) {
      return cg_coord_read(file.fn(), base, zone, names[static_cast<std::size_t>(axis)], CGNS_ENUMV(RealDouble),
                           rangeMin.data(), rangeMax.data(), out);
    });
    for (std::size_t n = 0; n < nodeCount; ++n) piece.points[n][axis] = static_cast<float>(values[n]);
  }
  (void)indexDims;
}

void readUnstructuredCells(const CgnsFile& file, int base, int zone, const std::string& place, MemoryEstimate& memory,
                           std::size_t nodeCount, ZonePiece& piece, Rejections& rejections,
                           std::vector<std::string>* notes) {
  int sections = 0;
  file.check(cg_nsections(file.fn(), base, zone, &sections), place, "counting the sections");
  for (int s = 1; s <= sections; ++s) {
    char name[kNameBuffer] = {};
    CGNS_ENUMT(ElementType_t) type{};
    cgsize_t start = 0, end = 0;
    int boundaryCount = 0, parentFlag = 0;
    file.check(cg_section_read(file.fn(), base, zone, s, name, &type, &start, &end, &boundaryCount, &parentFlag),
               place + ": section " + std::to_string(s), "reading");
    const std::string where = place + ": section '" + trimmed(name, sizeof name) + "'";
    if (end < start || start < 1) throwInputError(file.source(), where, "element range " + std::to_string(start) + ".." +
                                                                            std::to_string(end));
    const auto count = static_cast<std::uint64_t>(end - start + 1);
    if (type != CGNS_ENUMV(MIXED)) {
      const ElementKind kind = classify(type);
      rejections.elements += count;
      if (kind == ElementKind::Lower) {
        if (notes) notes->push_back(file.source() + ": " + where + ": " + std::to_string(count) + " " + typeName(type) +
                                    " elements skipped (not volume cells)");
        continue;
      }
      if (kind == ElementKind::Volume) {
        rejections.volumeTypes[typeName(type)] += count;
        continue;
      }
    }
    cgsize_t dataSize = 0;
    file.check(cg_ElementDataSize(file.fn(), base, zone, s, &dataSize), where, "reading the data size");
    if (dataSize < 0 || (type == CGNS_ENUMV(HEXA_8) && static_cast<std::uint64_t>(dataSize) != count * 8))
      throwInputError(file.source(), where, "holds " + std::to_string(dataSize) + " values for " +
                                                std::to_string(count) + " elements");
    memory.require(saturatingProduct(static_cast<std::uint64_t>(dataSize) + count + 1, sizeof(cgsize_t)), where,
                   "reading the connectivity");
    std::vector<cgsize_t> elements(static_cast<std::size_t>(dataSize));
    std::vector<cgsize_t> offsets;
    if (type == CGNS_ENUMV(MIXED)) {
      offsets.resize(static_cast<std::size_t>(count) + 1);
      file.check(cg_poly_elements_read(file.fn(), base, zone, s, elements.data(), offsets.data(), nullptr), where,
                 "reading the elements");
    } else {
      file.check(cg_elements_read(file.fn(), base, zone, s, elements.data(), nullptr), where, "reading the elements");
    }
    const auto addHex = [&](const cgsize_t* nodes, std::uint64_t element) {
      mesh::Hex hex{};
      for (std::size_t c = 0; c < 8; ++c) {
        if (nodes[c] < 1 || static_cast<std::uint64_t>(nodes[c]) > nodeCount)
          throwInputError(file.source(), where + ": element " + std::to_string(element),
                          "node " + std::to_string(nodes[c]) + " out of range [1, " + std::to_string(nodeCount) + "]");
        hex[c] = static_cast<mesh::NodeId>(nodes[c] - 1);
      }
      piece.mesh.cells.push_back(hex);
      piece.cellValueIndex.push_back(static_cast<std::int64_t>(element) - 1);
      ++rejections.hexes;
    };
    if (type == CGNS_ENUMV(HEXA_8)) {
      rejections.elements += 0;  // counted above
      memory.add(saturatingProduct(count, sizeof(mesh::Hex) + sizeof(std::int64_t)), where, "the cells");
      for (std::uint64_t e = 0; e < count; ++e) addHex(elements.data() + 8 * e, static_cast<std::uint64_t>(start) + e);
      continue;
    }
    // MIXED: each element is its type code followed by its nodes; offsets[e] is where it starts.
    std::uint64_t lower = 0;
    for (std::uint64_t e = 0; e < count; ++e) {
      const cgsize_t at = offsets[e];
      const cgsize_t next = offsets[e + 1];
      if (at < 0 || next <= at || next > dataSize)
        throwInputError(file.source(), where + ": element " + std::to_string(start + static_cast<cgsize_t>(e)),
                        "offsets out of order");
      const auto elementType = static_cast<CGNS_ENUMT(ElementType_t)>(elements[static_cast<std::size_t>(at)]);
      ++rejections.elements;
      switch (classify(elementType)) {
        case ElementKind::Hex8:
          if (next - at != 9)
            throwInputError(file.source(), where + ": element " + std::to_string(start + static_cast<cgsize_t>(e)),
                            "HEXA_8 with " + std::to_string(next - at - 1) + " nodes");
          memory.add(sizeof(mesh::Hex) + sizeof(std::int64_t), where, "the cells");
          addHex(elements.data() + at + 1, static_cast<std::uint64_t>(start) + e);
          break;
        case ElementKind::Volume: ++rejections.volumeTypes[typeName(elementType)]; break;
        case ElementKind::Lower: ++lower; break;
      }
    }
    if (lower > 0 && notes)
      notes->push_back(file.source() + ": " + where + ": " + std::to_string(lower) +
                       " surface, line or point elements skipped (not volume cells)");
  }
}

void addStructuredCells(const std::array<std::size_t, 3>& vertices, MemoryEstimate& memory, const std::string& place,
                        ZonePiece& piece) {
  const std::size_t ni = vertices[0], nj = vertices[1], nk = vertices[2];
  const std::uint64_t cells = saturatingProduct(ni - 1, nj - 1, nk - 1);
  memory.add(saturatingProduct(cells, sizeof(mesh::Hex)), place, "the cells");
  piece.mesh.cells.reserve(static_cast<std::size_t>(cells));
  const auto node = [&](std::size_t i, std::size_t j, std::size_t k) {
    return static_cast<mesh::NodeId>(i + ni * (j + nj * k));
  };
  for (std::size_t k = 0; k + 1 < nk; ++k)
    for (std::size_t j = 0; j + 1 < nj; ++j)
      for (std::size_t i = 0; i + 1 < ni; ++i) {
        mesh::Hex hex{};
        for (std::size_t c = 0; c < 8; ++c)
          hex[c] = node(i + static_cast<std::size_t>(mesh::kHexCorner[c][0]),
                        j + static_cast<std::size_t>(mesh::kHexCorner[c][1]),
                        k + static_cast<std::size_t>(mesh::kHexCorner[c][2]));
        piece.mesh.cells.push_back(hex);
      }
}

void readSolutions(const CgnsFile& file, int base, int zone, const std::string& place, MemoryEstimate& memory,
                   bool structured, const std::array<cgsize_t, 3>& vertexMax, const std::array<cgsize_t, 3>& cellMax,
                   std::size_t cellValues, const SolutionPointers& pointers, ZonePiece& piece,
                   std::vector<std::string>* notes) {
  int solutions = 0;
  file.check(cg_nsols(file.fn(), base, zone, &solutions), place, "counting the solutions");
  std::vector<mesh::DataArray> pointArrays, cellArrays;
  const std::size_t nodeCount = piece.mesh.points.size();
  for (int s = 1; s <= solutions; ++s) {
    char name[kNameBuffer] = {};
    CGNS_ENUMT(GridLocation_t) location{};
    file.check(cg_sol_info(file.fn(), base, zone, s, name, &location), place + ": solution " + std::to_string(s),
               "reading");
    const std::string solution = trimmed(name, sizeof name);
    const std::string where = place + ": FlowSolution '" + solution + "'";
    if (pointers.present && pointers.names.count(solution) == 0) continue;  // another step's
    const bool atVertex = location == CGNS_ENUMV(Vertex);
    const bool atCell = location == CGNS_ENUMV(CellCenter);
    CGNS_ENUMT(PointSetType_t) pointSet{};
    cgsize_t points = 0;
    file.check(cg_sol_ptset_info(file.fn(), base, zone, s, &pointSet, &points), where, "reading the point set");
    int dataDim = 0;
    std::array<cgsize_t, 12> dims{};
    file.check(cg_sol_size(file.fn(), base, zone, s, &dataDim, dims.data()), where, "reading the size");
    std::uint64_t declared = 1;
    for (int d = 0; d < dataDim && d < 12; ++d) declared = saturatingProduct(declared, static_cast<std::uint64_t>(std::max<cgsize_t>(dims[static_cast<std::size_t>(d)], 0)));
    const std::size_t expected = atVertex ? nodeCount : cellValues;
    std::string skip;
    if (!atVertex && !atCell) skip = "not at Vertex or CellCenter";
    else if (pointSet != CGNS_ENUMV(PointSetTypeNull) || points != 0) skip = "given on a point list";
    else if (declared != expected) skip = "holds " + std::to_string(declared) + " values per field, not " +
                                          std::to_string(expected) + " (rind planes?)";
    if (!skip.empty()) {
      if (notes) notes->push_back(file.source() + ": " + where + ": skipped (" + skip + ")");
      continue;
    }
    int fields = 0;
    file.check(cg_nfields(file.fn(), base, zone, s, &fields), where, "counting the fields");
    for (int f = 1; f <= fields; ++f) {
      char fieldName[kNameBuffer] = {};
      CGNS_ENUMT(DataType_t) type{};
      file.check(cg_field_info(file.fn(), base, zone, s, f, &type, fieldName), where, "reading field " + std::to_string(f));
      const std::string field = trimmed(fieldName, sizeof fieldName);
      const std::string fieldPlace = where + ": " + field;
      if (type != CGNS_ENUMV(RealDouble) && type != CGNS_ENUMV(RealSingle) && type != CGNS_ENUMV(Integer) &&
          type != CGNS_ENUMV(LongInteger)) {
        if (notes) notes->push_back(file.source() + ": " + fieldPlace + ": skipped (not a number)");
        continue;
      }
      memory.add(saturatingProduct(expected, sizeof(float)), fieldPlace, "the values");
      std::array<cgsize_t, 3> rangeMin{1, 1, 1};
      std::array<cgsize_t, 3> rangeMax = atVertex ? vertexMax : cellMax;
      if (!structured) rangeMax = {static_cast<cgsize_t>(expected), 1, 1};
      const std::vector<double> values = readDoubles(file, memory, expected, fieldPlace, [&](double* out) {
        return cg_field_read(file.fn(), base, zone, s, fieldName, CGNS_ENUMV(RealDouble), rangeMin.data(),
                             rangeMax.data(), out);
      });
      mesh::DataArray array;
      array.name = field;
      array.sourceType = type == CGNS_ENUMV(RealDouble)  ? ScalarType::Float64
                         : type == CGNS_ENUMV(RealSingle) ? ScalarType::Float32
                         : type == CGNS_ENUMV(Integer)    ? ScalarType::Int32
                                                          : ScalarType::Int64;
      if (atVertex) {
        array.values.resize(nodeCount);
        std::transform(values.begin(), values.end(), array.values.begin(), [](double v) { return static_cast<float>(v); });
        pointArrays.push_back(std::move(array));
      } else {
        // Structured: one value per cell in cell order; unstructured: by element number.
        array.values.resize(piece.mesh.cells.size());
        for (std::size_t c = 0; c < piece.mesh.cells.size(); ++c) {
          const std::int64_t index = structured ? static_cast<std::int64_t>(c) : piece.cellValueIndex[c];
          if (index < 0 || static_cast<std::size_t>(index) >= values.size())
            throwInputError(file.source(), fieldPlace,
                            "element " + std::to_string(index + 1) + " has no cell-centred value (the zone declares " +
                                std::to_string(values.size()) + " cells; volume elements must be numbered first)");
          array.values[c] = static_cast<float>(values[static_cast<std::size_t>(index)]);
        }
        cellArrays.push_back(std::move(array));
      }
    }
  }
  for (mesh::DataArray& a : assembleComponentVectors(std::move(pointArrays))) piece.mesh.pointData.add(std::move(a));
  for (mesh::DataArray& a : assembleComponentVectors(std::move(cellArrays))) piece.mesh.cellData.add(std::move(a));
}

}  // namespace

std::vector<double> cgnsTimeValues(const std::filesystem::path& path) {
  const CgnsFile file(path);
  const int base = volumeBase(file, nullptr);
  return readTimes(file, base, defaultReadLimits().memoryBudgetBytes).values;
}

mesh::HexMesh readCgns(const std::filesystem::path& path, std::size_t timeStep, const ReadLimits& limits,
                       std::vector<std::string>* notes) {
  const CgnsFile file(path);
  const std::string& source = file.source();
  MemoryEstimate memory(limits.memoryBudgetBytes, source);
  const int base = volumeBase(file, notes);
  const TimeInfo times = readTimes(file, base, limits.memoryBudgetBytes);
  if (timeStep >= std::max<std::size_t>(times.steps, 1))
    throwInputError(source, "BaseIterativeData", "step " + std::to_string(timeStep) + " requested; the file has " +
                                                     std::to_string(std::max<std::size_t>(times.steps, 1)) +
                                                     " (0-based)");

  int zones = 0;
  file.check(cg_nzones(file.fn(), base, &zones), "zones", "counting the zones");
  if (zones < 1) throwInputError(source, "zones", "the base has no zones");
  std::vector<mesh::HexMesh> pieces;
  Rejections rejections;
  std::uint64_t totalNodes = 0, totalCells = 0;
  for (int z = 1; z <= zones; ++z) {
    char name[kNameBuffer] = {};
    std::array<cgsize_t, 9> size{};
    CGNS_ENUMT(ZoneType_t) zoneType{};
    file.check(cg_zone_type(file.fn(), base, z, &zoneType), "zone " + std::to_string(z), "reading the zone type");
    file.check(cg_zone_read(file.fn(), base, z, name, size.data()), "zone " + std::to_string(z), "reading");
    const std::string place = "zone '" + trimmed(name, sizeof name) + "'";
    const bool structured = zoneType == CGNS_ENUMV(Structured);
    if (!structured && zoneType != CGNS_ENUMV(Unstructured))
      throwInputError(source, place, "zone type neither Structured nor Unstructured");
    ZonePiece piece;
    std::size_t nodeCount = 0, cellValues = 0;
    std::array<cgsize_t, 3> vertexMax{1, 1, 1}, cellMax{1, 1, 1};
    if (structured) {
      std::array<std::size_t, 3> vertices{};
      for (std::size_t a = 0; a < 3; ++a) {
        if (size[a] < 2)
          throwInputError(source, place, "structured zone of " + std::to_string(size[0]) + " x " +
                                             std::to_string(size[1]) + " x " + std::to_string(size[2]) +
                                             " vertices: each direction needs at least 2");
        vertices[a] = static_cast<std::size_t>(size[a]);
        vertexMax[a] = size[a];
        cellMax[a] = size[a] - 1;
      }
      const std::uint64_t nodes = saturatingProduct(vertices[0], vertices[1], vertices[2]);
      const std::uint64_t cells = saturatingProduct(vertices[0] - 1, vertices[1] - 1, vertices[2] - 1);
      if (nodes > mesh::kMaxNodes || cells > mesh::kMaxCells)
        throwInputError(source, place, std::to_string(nodes) + " vertices and " + std::to_string(cells) +
                                           " cells: past the 32-bit limit");
      nodeCount = static_cast<std::size_t>(nodes);
      cellValues = static_cast<std::size_t>(cells);
    } else {
      if (size[0] < 0 || size[1] < 0) throwInputError(source, place, "negative vertex or cell count");
      if (static_cast<std::uint64_t>(size[0]) > mesh::kMaxNodes)
        throwInputError(source, place, std::to_string(size[0]) + " vertices: past the 32-bit limit");
      nodeCount = static_cast<std::size_t>(size[0]);
      cellValues = static_cast<std::size_t>(size[1]);
      vertexMax = {size[0], 1, 1};
      cellMax = {size[1], 1, 1};
    }
    totalNodes += nodeCount;
    if (totalNodes > mesh::kMaxNodes) throwInputError(source, place, "the zones' vertices pass the 32-bit limit");
    readCoordinates(file, base, z, place, memory, vertexMax, structured ? 3 : 1, nodeCount, piece.mesh);
    if (structured)
      addStructuredCells({static_cast<std::size_t>(size[0]), static_cast<std::size_t>(size[1]),
                          static_cast<std::size_t>(size[2])},
                         memory, place, piece);
    else
      readUnstructuredCells(file, base, z, place, memory, nodeCount, piece, rejections, notes);
    totalCells += piece.mesh.cells.size();
    if (totalCells > mesh::kMaxCells) throwInputError(source, place, "the zones' cells pass the 32-bit limit");
    if (!rejections.volumeTypes.empty()) continue;  // the file is rejected below, with all zones counted
    const SolutionPointers pointers = solutionPointers(file, base, z, timeStep, place, limits.memoryBudgetBytes);
    readSolutions(file, base, z, place, memory, structured, vertexMax, cellMax, cellValues, pointers, piece, notes);
    pieces.push_back(std::move(piece.mesh));
  }
  if (!rejections.volumeTypes.empty()) {
    std::string counts;
    std::uint64_t total = 0;
    for (const auto& [type, count] : rejections.volumeTypes) {
      counts += (counts.empty() ? "" : ", ") + std::to_string(count) + " " + type;
      total += count;
    }
    throwInputError(source, "sections",
                    std::to_string(total) + " volume elements are not HEXA_8 (" + counts + ", " +
                        std::to_string(rejections.hexes) + " HEXA_8); vrf renders hexahedral meshes only");
  }
  // Merging by coordinates holds the pieces and the merged mesh at once.
  memory.require(memory.bytes(), "zones", "merging the zones");
  return mesh::mergeSharedNodes(std::move(pieces), source);
}

}  // namespace vrf::io
