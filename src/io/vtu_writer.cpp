#include "vrf/io/vtu_writer.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string_view>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/core/signal_cleanup.h"
#include "vrf/mesh/vtk_cell_type.h"

namespace vrf::io {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the writer declares byte_order=\"LittleEndian\" and copies native values");

/// Blocks filled and compressed together: one fill call per batch (the callback may run in
/// parallel inside), then the blocks are compressed in parallel and appended in order.
constexpr std::size_t kBlocksPerBatch = 16;

std::string systemReason() { return std::strerror(errno); }

/// The spool of encoded array data: a temporary file beside the output, removed when the
/// object dies (success or failure), so no stray file survives an exception.
class Spool {
 public:
  explicit Spool(const std::filesystem::path& target) : target_(target) {
    path_ = siblingScratchPath(target, "spool");
    cleanupSlot_ = registerTemporary(path_);  // SIGINT/SIGTERM remove it too
    file_ = std::fopen(path_.c_str(), "w+bx");
    if (file_ == nullptr) {
      unregisterTemporary(cleanupSlot_);
      fail("cannot create output file");
    }
  }
  ~Spool() {
    if (file_ != nullptr) std::fclose(file_);
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
    unregisterTemporary(cleanupSlot_);
  }
  Spool(const Spool&) = delete;
  Spool& operator=(const Spool&) = delete;

  std::uint64_t position() const { return position_; }

  void write(const void* data, std::size_t bytes) {
    if (bytes != 0 && std::fwrite(data, 1, bytes, file_) != bytes) fail("spool write failed");
    position_ += bytes;
  }

  /// Overwrites bytes at `at` (a header reserved earlier), then returns to the end.
  void patch(std::uint64_t at, const void* data, std::size_t bytes) {
    if (::fseeko(file_, static_cast<off_t>(at), SEEK_SET) != 0 ||
        std::fwrite(data, 1, bytes, file_) != bytes || ::fseeko(file_, 0, SEEK_END) != 0)
      fail("spool patch failed");
  }

  /// Appends the whole spool to `out` in bounded chunks.
  void copyTo(AtomicOutputFile& out) {
    if (std::fflush(file_) != 0 || ::fseeko(file_, 0, SEEK_SET) != 0) fail("spool rewind failed");
    std::vector<std::byte> buffer(std::size_t{4} << 20);
    std::uint64_t left = position_;
    while (left > 0) {
      const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(left, buffer.size()));
      if (std::fread(buffer.data(), 1, want, file_) != want) fail("spool read failed");
      out.write(std::span<const std::byte>(buffer.data(), want));
      left -= want;
    }
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throwInputError(target_.string(), "", what + ": " + systemReason());
  }

  std::filesystem::path target_;
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::uint64_t position_ = 0;
  int cleanupSlot_ = -1;
};

/// One array as the encoder sees it: a byte producer over tuples.
struct EncodedArray {
  std::string name;
  int components = 1;
  ScalarType type = ScalarType::Float32;
  std::uint64_t tuples = 0;
  std::function<void(std::uint64_t, std::uint64_t, std::span<std::byte>)> fill;
  std::uint64_t offset = 0;  ///< Position in the appended data, set by the encoder.
};

std::uint64_t checkedProduct(std::uint64_t a, std::uint64_t b, const std::filesystem::path& path) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a)
    throwInputError(path.string(), "", "array size overflows 64 bits");
  return a * b;
}

/// Writes one array into the spool: UInt64 byte count + raw bytes, or the zlib block header
/// [nblocks, blocksize, lastblocksize, csize...] + compressed blocks. Blocks hold whole tuples.
void encodeArray(EncodedArray& array, Spool& spool, const VtuWriteOptions& options,
                 const std::filesystem::path& path) {
  const std::uint64_t tupleBytes = scalarSize(array.type) * static_cast<std::uint64_t>(array.components);
  const std::uint64_t totalBytes = checkedProduct(array.tuples, tupleBytes, path);
  const std::uint64_t tuplesPerBlock = std::max<std::uint64_t>(1, options.blockBytes / tupleBytes);
  const std::uint64_t blockBytes = tuplesPerBlock * tupleBytes;
  const std::uint64_t blocks = (array.tuples + tuplesPerBlock - 1) / tuplesPerBlock;
  array.offset = spool.position();

  std::vector<std::uint64_t> header;
  if (options.compress) {
    // The three counts first, then room for the block sizes (an assign() and indexing here draws
    // GCC 12's false -Wnull-dereference at -O3).
    header = {blocks, blockBytes, blocks == 0 ? 0 : totalBytes - (blocks - 1) * blockBytes};
    header.resize(3 + blocks, 0);
  } else {
    header.assign(1, totalBytes);
  }
  const std::uint64_t headerAt = spool.position();
  spool.write(header.data(), header.size() * sizeof(std::uint64_t));

  const std::size_t batchBlocks = options.compress ? kBlocksPerBatch : 1;
  std::vector<std::byte> raw(static_cast<std::size_t>(std::min<std::uint64_t>(blockBytes * batchBlocks, totalBytes)));
  std::vector<std::vector<Bytef>> packed(options.compress ? batchBlocks : 0);
  std::vector<uLongf> packedSize(batchBlocks, 0);
  for (std::uint64_t firstBlock = 0; firstBlock < blocks; firstBlock += batchBlocks) {
    const std::uint64_t lastBlock = std::min<std::uint64_t>(blocks, firstBlock + batchBlocks);
    const std::uint64_t begin = firstBlock * tuplesPerBlock;
    const std::uint64_t end = std::min(array.tuples, lastBlock * tuplesPerBlock);
    const std::size_t bytes = static_cast<std::size_t>((end - begin) * tupleBytes);
    array.fill(begin, end, std::span<std::byte>(raw.data(), bytes));
    if (!options.compress) {
      spool.write(raw.data(), bytes);
      continue;
    }
    const std::size_t count = static_cast<std::size_t>(lastBlock - firstBlock);
    parallelForChunks(count, 1, [&](std::size_t b, std::size_t) {
      const std::size_t from = static_cast<std::size_t>(b * blockBytes);
      const std::size_t size = std::min<std::size_t>(static_cast<std::size_t>(blockBytes), bytes - from);
      packed[b].resize(compressBound(static_cast<uLong>(size)));
      packedSize[b] = static_cast<uLongf>(packed[b].size());
      const int status = compress2(packed[b].data(), &packedSize[b],
                                   reinterpret_cast<const Bytef*>(raw.data() + from),
                                   static_cast<uLong>(size), options.compressionLevel);
      if (status != Z_OK) throw InternalError("zlib compress2 failed with status " + std::to_string(status));
    });
    for (std::size_t b = 0; b < count; ++b) {
      header[3 + firstBlock + b] = packedSize[b];
      spool.write(packed[b].data(), packedSize[b]);
    }
  }
  if (options.compress) spool.patch(headerAt, header.data(), header.size() * sizeof(std::uint64_t));
}

std::string escapeXml(std::string_view text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string dataArrayTag(const EncodedArray& array, std::string_view indent) {
  std::string tag = std::string(indent) + "<DataArray type=\"" + std::string(xmlName(array.type)) +
                    "\" Name=\"" + escapeXml(array.name) + "\"";
  if (array.components != 1) tag += " NumberOfComponents=\"" + std::to_string(array.components) + "\"";
  tag += " format=\"appended\" offset=\"" + std::to_string(array.offset) + "\"/>\n";
  return tag;
}

std::string xmlHeader(const VtuGrid& grid, const std::vector<EncodedArray>& arrays, bool compress) {
  // arrays: Points, connectivity, offsets, types, then point data, then cell data.
  std::string xml = "<?xml version=\"1.0\"?>\n";
  xml += "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"";
  if (compress) xml += " compressor=\"vtkZLibDataCompressor\"";
  xml += ">\n  <UnstructuredGrid>\n";
  xml += "    <Piece NumberOfPoints=\"" + std::to_string(grid.points) + "\" NumberOfCells=\"" +
         std::to_string(grid.cells) + "\">\n";
  const std::size_t firstPointArray = 4;
  const std::size_t firstCellArray = firstPointArray + grid.pointData.size();
  xml += "      <PointData>\n";
  for (std::size_t i = firstPointArray; i < firstCellArray; ++i) xml += dataArrayTag(arrays[i], "        ");
  xml += "      </PointData>\n      <CellData>\n";
  for (std::size_t i = firstCellArray; i < arrays.size(); ++i) xml += dataArrayTag(arrays[i], "        ");
  xml += "      </CellData>\n      <Points>\n";
  xml += dataArrayTag(arrays[0], "        ");
  xml += "      </Points>\n      <Cells>\n";
  for (std::size_t i = 1; i < 4; ++i) xml += dataArrayTag(arrays[i], "        ");
  xml += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _";
  return xml;
}

void checkGrid(const VtuGrid& grid, const std::filesystem::path& path) {
  const auto bad = [&](const std::string& what) { throwInputError(path.string(), "", what); };
  if (grid.pointType != ScalarType::Float32 && grid.pointType != ScalarType::Float64)
    bad("points must be Float32 or Float64");
  if ((grid.points > 0 && !grid.fillPoints) || (grid.cells > 0 && !grid.fillConnectivity))
    bad("grid has no point or connectivity producer");
  const auto checkArrays = [&](const std::vector<VtuArray>& list, std::uint64_t tuples, const char* kind) {
    for (const VtuArray& a : list) {
      if (a.components < 1) bad(std::string(kind) + " array '" + a.name + "' has no components");
      if (a.tuples != tuples)
        bad(std::string(kind) + " array '" + a.name + "' has " + std::to_string(a.tuples) +
            " tuples, expected " + std::to_string(tuples));
      if (a.tuples > 0 && !a.fill) bad(std::string(kind) + " array '" + a.name + "' has no producer");
    }
  };
  checkArrays(grid.pointData, grid.points, "point");
  checkArrays(grid.cellData, grid.cells, "cell");
}

/// The four geometry arrays of the file as byte producers over the grid's callbacks.
std::vector<EncodedArray> geometryArrays(const VtuGrid& grid) {
  std::vector<EncodedArray> arrays;
  arrays.push_back({"Points", 3, grid.pointType, grid.points, grid.fillPoints, 0});
  // Connectivity tuples are single ids; the grid callback works in whole cells (8 ids), and
  // blocks hold whole tuples, so a block may start or end inside a cell: fetch whole cells and
  // copy the requested ids.
  arrays.push_back({"connectivity", 1, ScalarType::Int64, grid.cells * 8,
                    [&grid](std::uint64_t begin, std::uint64_t end, std::span<std::byte> out) {
                      const std::uint64_t firstCell = begin / 8;
                      const std::uint64_t lastCell = (end + 7) / 8;
                      std::vector<std::int64_t> ids(static_cast<std::size_t>((lastCell - firstCell) * 8));
                      grid.fillConnectivity(firstCell, lastCell, ids);
                      std::memcpy(out.data(), ids.data() + (begin - firstCell * 8), out.size());
                    },
                    0});
  arrays.push_back({"offsets", 1, ScalarType::Int64, grid.cells,
                    [](std::uint64_t begin, std::uint64_t end, std::span<std::byte> out) {
                      for (std::uint64_t i = begin; i < end; ++i) {
                        const auto value = static_cast<std::int64_t>(8 * (i + 1));
                        std::memcpy(out.data() + (i - begin) * sizeof value, &value, sizeof value);
                      }
                    },
                    0});
  arrays.push_back({"types", 1, ScalarType::UInt8, grid.cells,
                    [](std::uint64_t, std::uint64_t, std::span<std::byte> out) {
                      std::fill(out.begin(), out.end(),
                                static_cast<std::byte>(mesh::VtkCellType::Hexahedron));
                    },
                    0});
  return arrays;
}

}  // namespace

void writeVtu(const VtuGrid& grid, const std::filesystem::path& path, const VtuWriteOptions& options) {
  // The output first: it refuses a bad target and sweeps stale scratch files before any spooling.
  AtomicOutputFile out(path);
  writeVtu(grid, out, options);
  out.commit();
}

void writeVtu(const VtuGrid& grid, AtomicOutputFile& out, const VtuWriteOptions& options) {
  const std::filesystem::path& path = out.targetPath();
  checkGrid(grid, path);
  if (options.compress && (options.compressionLevel < 1 || options.compressionLevel > 9))
    throwInputError(path.string(), "", "zlib compression level must be 1..9");
  std::vector<EncodedArray> arrays = geometryArrays(grid);
  for (const VtuArray& a : grid.pointData) arrays.push_back({a.name, a.components, a.type, a.tuples, a.fill, 0});
  for (const VtuArray& a : grid.cellData) arrays.push_back({a.name, a.components, a.type, a.tuples, a.fill, 0});
  Spool spool(path);
  for (EncodedArray& a : arrays) encodeArray(a, spool, options, path);

  out.write(xmlHeader(grid, arrays, options.compress));
  spool.copyTo(out);
  out.write("\n  </AppendedData>\n</VTKFile>\n");
}

VtuGrid describeMesh(const mesh::HexMesh& mesh) {
  VtuGrid grid;
  grid.points = mesh.points.size();
  grid.cells = mesh.cells.size();
  grid.pointType = ScalarType::Float32;
  grid.fillPoints = [&mesh](std::uint64_t begin, std::uint64_t end, std::span<std::byte> out) {
    for (std::uint64_t i = begin; i < end; ++i)
      std::memcpy(out.data() + (i - begin) * 3 * sizeof(float), mesh.points[i].data(), 3 * sizeof(float));
  };
  grid.fillConnectivity = [&mesh](std::uint64_t begin, std::uint64_t end, std::span<std::int64_t> out) {
    for (std::uint64_t c = begin; c < end; ++c)
      for (std::size_t k = 0; k < 8; ++k) out[(c - begin) * 8 + k] = mesh.cells[c][k];
  };
  // Values are float32 in memory; an array that came from Float64 is written as Float64 (exact
  // widening) so that a round trip keeps its sourceType too.
  const auto describe = [](const mesh::DataArray& array) {
    const ScalarType type = array.sourceType == ScalarType::Float64 ? ScalarType::Float64 : ScalarType::Float32;
    VtuArray out{array.name, array.components, type, array.tuples(), {}};
    const auto components = static_cast<std::uint64_t>(array.components);
    out.fill = [&array, type, components](std::uint64_t begin, std::uint64_t end, std::span<std::byte> bytes) {
      const float* values = array.values.data() + begin * components;
      const std::uint64_t count = (end - begin) * components;
      if (type == ScalarType::Float32) {
        std::memcpy(bytes.data(), values, count * sizeof(float));
        return;
      }
      for (std::uint64_t i = 0; i < count; ++i) {
        const double wide = values[i];
        std::memcpy(bytes.data() + i * sizeof wide, &wide, sizeof wide);
      }
    };
    return out;
  };
  for (const mesh::DataArray& a : mesh.pointData.arrays()) grid.pointData.push_back(describe(a));
  for (const mesh::DataArray& a : mesh.cellData.arrays()) grid.cellData.push_back(describe(a));
  if (!mesh.globalNodeIds.empty()) {
    VtuArray ids{"GlobalNodeIds", 1, ScalarType::Int64, mesh.globalNodeIds.size(), {}};
    ids.fill = [&mesh](std::uint64_t begin, std::uint64_t end, std::span<std::byte> bytes) {
      std::memcpy(bytes.data(), mesh.globalNodeIds.data() + begin, (end - begin) * sizeof(std::int64_t));
    };
    grid.pointData.push_back(std::move(ids));
  }
  return grid;
}

void writeVtu(const mesh::HexMesh& mesh, const std::filesystem::path& path, const VtuWriteOptions& options) {
  writeVtu(describeMesh(mesh), path, options);
}

void writeVtu(const mesh::HexMesh& mesh, AtomicOutputFile& out, const VtuWriteOptions& options) {
  writeVtu(describeMesh(mesh), out, options);
}

}  // namespace vrf::io
