#include "vrf/io/exodus_reader.h"

#include <exodusII.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <string_view>

#include "vrf/core/error.h"
#include "vrf/io/component_vectors.h"
#include "vrf/io/input_file.h"
#include "netcdf_classic_extent.h"

namespace vrf::io {
namespace {

/// Longest variable or block name read (Exodus allows up to 80 since 5.x; MOOSE uses 32).
constexpr int kMaxNameLength = 255;

/// The most of a file's head read to find where its classic netCDF header ends.
constexpr std::size_t kHeaderBytes = 16u << 20;

/// netCDF reads a truncated classic file's missing data as zeros without complaint: compare the
/// size its header declares with the file's before opening it.
void checkClassicLength(const std::filesystem::path& path, const std::string& source) {
  std::error_code error;
  const std::uint64_t size = std::filesystem::file_size(path, error);
  if (error) throwInputError(source, "", "cannot read the file size (" + error.message() + ")");
  std::ifstream in(path, std::ios::binary);
  std::string head(static_cast<std::size_t>(std::min<std::uint64_t>(size, kHeaderBytes)), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  const std::optional<NetcdfClassicExtent> extent = netcdfClassicExtent(head);
  if (!extent) return;  // netCDF-4 (HDF5) or not netCDF at all: the library decides
  if (!extent->headerComplete) {
    if (head.size() < size) return;  // a header past kHeaderBytes: left to the library
    throwInputError(source, "header", "the netCDF header is malformed or truncated");
  }
  if (extent->dataEnd > size)
    throwInputError(source, "", "truncated: the netCDF header declares " + std::to_string(extent->dataEnd) +
                                    " bytes, the file has " + std::to_string(size));
}

/// An open Exodus file; closes on every path out, so an InputError leaks no handle.
class ExodusFile {
 public:
  explicit ExodusFile(const std::filesystem::path& path) : source_(path.string()) {
    requireRegularFile(path);
    checkClassicLength(path, source_);
    // Quiet: the library would print its own messages to stderr, and with EX_ABORT exit.
    ex_opts(0);
    int computeWordSize = sizeof(double);
    int ioWordSize = 0;
    float version = 0.0f;
    id_ = ex_open(source_.c_str(), EX_READ, &computeWordSize, &ioWordSize, &version);
    if (id_ < 0) throwInputError(source_, "", "not a readable Exodus II file (" + libraryMessage() + ")");
    ex_set_int64_status(id_, EX_ALL_INT64_API);
    const std::int64_t longest = ex_inquire_int(id_, EX_INQ_DB_MAX_USED_NAME_LENGTH);
    nameLength_ = static_cast<int>(std::clamp<std::int64_t>(longest, MAX_STR_LENGTH, kMaxNameLength));
    ex_set_max_name_length(id_, nameLength_);
  }
  ~ExodusFile() {
    if (id_ >= 0) ex_close(id_);
  }
  ExodusFile(const ExodusFile&) = delete;
  ExodusFile& operator=(const ExodusFile&) = delete;

  int id() const { return id_; }
  int nameLength() const { return nameLength_; }
  const std::string& source() const { return source_; }

  /// Throws "<file>: <place>: <what> (<library message>)" unless `status` is success (warnings,
  /// positive codes, are accepted as the library itself does).
  void check(int status, std::string_view place, std::string_view what) const {
    if (status < 0) throwInputError(source_, place, std::string(what) + " failed (" + libraryMessage() + ")");
  }

  /// The one-line message of the library's last error.
  static std::string libraryMessage() {
    const char* message = nullptr;
    const char* function = nullptr;
    int code = 0;
    ex_get_err(&message, &function, &code);
    std::string text = message && *message ? message : "unknown error";
    std::replace(text.begin(), text.end(), '\n', ' ');
    return text + ", code " + std::to_string(code);
  }

 private:
  std::string source_;
  int id_ = -1;
  int nameLength_ = MAX_STR_LENGTH;
};

enum class BlockKind { Hex8, Unsupported3d, Skipped };

std::string upper(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return text;
}

/// Exodus element type names (case varies by writer: "HEX8", "hex8", "HEX", "SHELL4").
BlockKind classify(const std::string& type, std::int64_t nodesPerElement) {
  const std::string t = upper(type);
  const auto starts = [&](std::string_view prefix) { return t.rfind(prefix, 0) == 0; };
  if ((t == "HEX8" || t == "HEX" || t == "HEXAHEDRON") && nodesPerElement == 8) return BlockKind::Hex8;
  if (starts("QUAD") || starts("SHELL") || starts("TRI") || starts("BAR") || starts("BEAM") || starts("TRUSS") ||
      starts("ROD") || starts("SPHERE") || starts("CIRCLE") || starts("EDGE") || starts("NSIDED") ||
      starts("POINT") || t == "NULL")
    return BlockKind::Skipped;
  return BlockKind::Unsupported3d;
}

std::vector<std::string> readNames(const ExodusFile& file, ex_entity_type type, int count) {
  std::vector<std::vector<char>> storage(static_cast<std::size_t>(count),
                                         std::vector<char>(static_cast<std::size_t>(file.nameLength()) + 1, '\0'));
  std::vector<char*> pointers;
  for (auto& s : storage) pointers.push_back(s.data());
  file.check(ex_get_variable_names(file.id(), type, count, pointers.data()), "variable names", "reading the names");
  std::vector<std::string> names;
  for (auto& s : storage) {
    s.back() = '\0';
    std::string name(s.data());
    while (!name.empty() && name.back() == ' ') name.pop_back();  // Fortran writers pad
    names.push_back(name);
  }
  return names;
}

int variableCount(const ExodusFile& file, ex_entity_type type, std::string_view place) {
  int count = 0;
  file.check(ex_get_variable_param(file.id(), type, &count), place, "reading the variable count");
  if (count < 0 || count > 100000)
    throwInputError(file.source(), place, "declares " + std::to_string(count) + " variables");
  return count;
}

std::size_t timeStepCount(const ExodusFile& file) {
  const std::int64_t steps = ex_inquire_int(file.id(), EX_INQ_TIME);
  if (steps < 0) throwInputError(file.source(), "time steps", "reading the step count failed");
  // Every step's time value takes at least 4 bytes of the file (a float word): a count past that
  // is a dimension no data stands behind, and would be allocated before any read fails.
  std::error_code error;
  const std::uint64_t size = std::filesystem::file_size(file.source(), error);
  if (error) throwInputError(file.source(), "", "cannot read the file size (" + error.message() + ")");
  if (static_cast<std::uint64_t>(steps) > size / 4)
    throwInputError(file.source(), "time steps",
                    "declares " + std::to_string(steps) + " time steps; a file of " + std::to_string(size) +
                        " bytes cannot hold their time values");
  return static_cast<std::size_t>(steps);
}

void convertValues(const std::vector<double>& from, std::vector<float>& to) {
  to.resize(from.size());
  std::transform(from.begin(), from.end(), to.begin(), [](double v) { return static_cast<float>(v); });
}

}  // namespace

std::vector<double> exodusTimeValues(const std::filesystem::path& path) {
  const ExodusFile file(path);
  const std::size_t steps = timeStepCount(file);
  MemoryEstimate memory(defaultReadLimits().memoryBudgetBytes, file.source());
  memory.add(saturatingProduct(steps, sizeof(double)), "time steps", "the time values");
  std::vector<double> times(steps);
  if (steps > 0) file.check(ex_get_all_times(file.id(), times.data()), "time steps", "reading the time values");
  return times;
}

mesh::HexMesh readExodus(const std::filesystem::path& path, std::size_t timeStep, const ReadLimits& limits,
                         std::vector<std::string>* notes) {
  const ExodusFile file(path);
  const std::string& source = file.source();
  MemoryEstimate memory(limits.memoryBudgetBytes, source);

  ex_init_params init{};
  file.check(ex_get_init_ext(file.id(), &init), "header", "reading the header");
  if (init.num_dim != 3)
    throwInputError(source, "header", std::to_string(init.num_dim) + "-D mesh; vrf reads 3-D hexahedral meshes");
  if (init.num_nodes < 0 || static_cast<std::uint64_t>(init.num_nodes) > mesh::kMaxNodes)
    throwInputError(source, "header", std::to_string(init.num_nodes) + " nodes: past the 32-bit limit of " +
                                          std::to_string(mesh::kMaxNodes));
  if (init.num_elem < 0 || init.num_elem_blk < 0 || init.num_elem_blk > init.num_elem + 1)
    throwInputError(source, "header", "declares " + std::to_string(init.num_elem) + " elements in " +
                                          std::to_string(init.num_elem_blk) + " blocks");
  const auto nodeCount = static_cast<std::size_t>(init.num_nodes);

  const std::size_t steps = timeStepCount(file);
  if (timeStep >= std::max<std::size_t>(steps, 1))
    throwInputError(source, "time steps", "step " + std::to_string(timeStep) + " requested; the file has " +
                                              std::to_string(steps) + " (0-based)");

  // Coordinates: float32 held, float64 read (the library converts to the compute word size).
  mesh::HexMesh result;
  memory.add(saturatingProduct(nodeCount, 3, sizeof(float)), "coordinates", "the node coordinates");
  memory.require(saturatingProduct(nodeCount, 3, sizeof(double)), "coordinates", "reading the coordinates");
  {
    std::vector<double> x(nodeCount), y(nodeCount), z(nodeCount);
    if (nodeCount > 0) file.check(ex_get_coord(file.id(), x.data(), y.data(), z.data()), "coordinates", "reading");
    result.points.resize(nodeCount);
    for (std::size_t n = 0; n < nodeCount; ++n)
      result.points[n] = Vec3f(static_cast<float>(x[n]), static_cast<float>(y[n]), static_cast<float>(z[n]));
  }

  // Element blocks.
  const auto blockCount = static_cast<std::size_t>(init.num_elem_blk);
  memory.require(saturatingProduct(blockCount, sizeof(std::int64_t)), "element blocks", "the block ids");
  std::vector<std::int64_t> blockIds(blockCount);
  if (blockCount > 0) file.check(ex_get_ids(file.id(), EX_ELEM_BLOCK, blockIds.data()), "element blocks", "reading the ids");

  struct HexBlock {
    std::size_t index;  // position among the file's blocks (truth table row)
    std::int64_t id;
    std::size_t elements;
  };
  std::vector<HexBlock> hexBlocks;
  std::map<std::string, std::uint64_t> unsupported;
  std::uint64_t elementsSeen = 0;
  std::uint64_t hexCount = 0;
  for (std::size_t b = 0; b < blockCount; ++b) {
    const std::string place = "element block " + std::to_string(blockIds[b]);
    std::vector<char> typeName(static_cast<std::size_t>(MAX_STR_LENGTH) + 1, '\0');
    std::int64_t elements = 0, nodesPerElement = 0, edges = 0, faces = 0, attributes = 0;
    file.check(ex_get_block(file.id(), EX_ELEM_BLOCK, blockIds[b], typeName.data(), &elements, &nodesPerElement, &edges,
                            &faces, &attributes),
               place, "reading the block");
    typeName.back() = '\0';
    const std::string type(typeName.data());
    if (elements < 0 || nodesPerElement < 0 || static_cast<std::uint64_t>(elements) > static_cast<std::uint64_t>(init.num_elem))
      throwInputError(source, place, "declares " + std::to_string(elements) + " elements of " +
                                         std::to_string(nodesPerElement) + " nodes (" + std::to_string(init.num_elem) +
                                         " in the file)");
    elementsSeen += static_cast<std::uint64_t>(elements);
    switch (classify(type, nodesPerElement)) {
      case BlockKind::Hex8:
        hexBlocks.push_back({b, blockIds[b], static_cast<std::size_t>(elements)});
        hexCount += static_cast<std::uint64_t>(elements);
        break;
      case BlockKind::Unsupported3d:
        unsupported[type + (type.empty() ? "" : " ") + "(" + std::to_string(nodesPerElement) + " nodes)"] +=
            static_cast<std::uint64_t>(elements);
        break;
      case BlockKind::Skipped:
        if (notes)
          notes->push_back(source + ": " + place + ": " + std::to_string(elements) + " " + type +
                           " elements skipped (not volume cells)");
        break;
    }
  }
  if (!unsupported.empty()) {
    std::string counts;
    std::uint64_t total = 0;
    for (const auto& [type, count] : unsupported) {
      counts += (counts.empty() ? "" : ", ") + std::to_string(count) + " " + type;
      total += count;
    }
    throwInputError(source, "element blocks",
                    std::to_string(total) + " of " + std::to_string(elementsSeen) + " elements are not HEX8 (" + counts +
                        ", " + std::to_string(hexCount) + " HEX8); vrf renders hexahedral meshes only");
  }
  if (hexCount > mesh::kMaxCells)
    throwInputError(source, "element blocks", std::to_string(hexCount) + " cells: past the 32-bit limit");

  memory.add(saturatingProduct(hexCount, sizeof(mesh::Hex)), "element blocks", "the cells");
  result.cells.reserve(static_cast<std::size_t>(hexCount));
  for (const HexBlock& block : hexBlocks) {
    const std::string place = "element block " + std::to_string(block.id);
    memory.require(saturatingProduct(block.elements, 8, sizeof(std::int64_t)), place, "reading the connectivity");
    std::vector<std::int64_t> connectivity(block.elements * 8);
    if (block.elements > 0)
      file.check(ex_get_conn(file.id(), EX_ELEM_BLOCK, block.id, connectivity.data(), nullptr, nullptr), place,
                 "reading the connectivity");
    for (std::size_t e = 0; e < block.elements; ++e) {
      mesh::Hex hex{};
      for (std::size_t c = 0; c < 8; ++c) {
        const std::int64_t node = connectivity[e * 8 + c];  // 1-based
        if (node < 1 || static_cast<std::uint64_t>(node) > nodeCount)
          throwInputError(source, place + ": element " + std::to_string(e + 1),
                          "node " + std::to_string(node) + " out of range [1, " + std::to_string(nodeCount) + "]");
        hex[c] = static_cast<mesh::NodeId>(node - 1);
      }
      result.cells.push_back(hex);
    }
  }

  if (steps == 0) return result;
  const int step = static_cast<int>(timeStep) + 1;  // the library counts from 1

  // Nodal variables.
  const int nodalCount = variableCount(file, EX_NODAL, "nodal variables");
  if (nodalCount > 0) {
    const std::vector<std::string> names = readNames(file, EX_NODAL, nodalCount);
    memory.add(saturatingProduct(nodeCount, static_cast<std::uint64_t>(nodalCount), sizeof(float)), "nodal variables",
               "the nodal variables");
    memory.require(saturatingProduct(nodeCount, sizeof(double)), "nodal variables", "reading one variable");
    std::vector<mesh::DataArray> arrays;
    std::vector<double> values(nodeCount);
    for (int v = 0; v < nodalCount; ++v) {
      const std::string place = "nodal variable '" + names[static_cast<std::size_t>(v)] + "'";
      file.check(ex_get_var(file.id(), step, EX_NODAL, v + 1, 1, static_cast<std::int64_t>(nodeCount), values.data()),
                 place, "reading step " + std::to_string(timeStep));
      mesh::DataArray array;
      array.name = names[static_cast<std::size_t>(v)];
      array.sourceType = ScalarType::Float64;
      convertValues(values, array.values);
      arrays.push_back(std::move(array));
    }
    for (mesh::DataArray& array : assembleComponentVectors(std::move(arrays))) result.pointData.add(std::move(array));
  }

  // Element variables, on the HEX8 blocks in block order.
  const int elementCount = variableCount(file, EX_ELEM_BLOCK, "element variables");
  if (elementCount > 0 && !hexBlocks.empty()) {
    const std::vector<std::string> names = readNames(file, EX_ELEM_BLOCK, elementCount);
    memory.require(saturatingProduct(blockCount, static_cast<std::uint64_t>(elementCount), sizeof(int)),
                   "element variables", "the truth table");
    std::vector<int> truth(blockCount * static_cast<std::size_t>(elementCount), 1);
    file.check(ex_get_truth_table(file.id(), EX_ELEM_BLOCK, static_cast<int>(blockCount), elementCount, truth.data()),
               "element variables", "reading the truth table");
    std::vector<mesh::DataArray> arrays;
    for (int v = 0; v < elementCount; ++v) {
      const std::string& name = names[static_cast<std::size_t>(v)];
      const bool everywhere = std::all_of(hexBlocks.begin(), hexBlocks.end(), [&](const HexBlock& block) {
        return truth[block.index * static_cast<std::size_t>(elementCount) + static_cast<std::size_t>(v)] != 0;
      });
      if (!everywhere) {
        if (notes) notes->push_back(source + ": element variable '" + name + "': not on every HEX8 block; skipped");
        continue;
      }
      memory.add(saturatingProduct(hexCount, sizeof(float)), "element variable '" + name + "'", "the values");
      mesh::DataArray array;
      array.name = name;
      array.sourceType = ScalarType::Float64;
      array.values.reserve(static_cast<std::size_t>(hexCount));
      for (const HexBlock& block : hexBlocks) {
        std::vector<double> values(block.elements);
        if (block.elements > 0)
          file.check(ex_get_var(file.id(), step, EX_ELEM_BLOCK, v + 1, block.id, static_cast<std::int64_t>(block.elements),
                                values.data()),
                     "element variable '" + name + "'", "reading block " + std::to_string(block.id));
        for (double value : values) array.values.push_back(static_cast<float>(value));
      }
      arrays.push_back(std::move(array));
    }
    for (mesh::DataArray& array : assembleComponentVectors(std::move(arrays))) result.cellData.add(std::move(array));
  }
  return result;
}

}  // namespace vrf::io
