#include "vrf/io/prepared_cache.h"

#include <fcntl.h>
#include <libdeflate.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cstring>
#include <functional>
#include <limits>
#include <set>
#include <type_traits>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/core/huge_pages.h"
#include "vrf/core/parallel.h"
#include "vrf/core/version_config.h"
#include "vrf/io/input_file.h"
#include "vrf/io/mesh_reader.h"

namespace vrf::io {
namespace {

/// The fixed part of the header: magic, format version, header length, header CRC, reserved.
constexpr std::size_t kFixedHeaderBytes = 24;
/// A header is a few hundred bytes (plus source paths and array names); anything past this is
/// not a header vrf wrote.
constexpr std::uint64_t kMaxHeaderBytes = 1u << 20;
/// Sections start at multiples of this, so that a mapped section is aligned for any element type.
constexpr std::uint64_t kSectionAlignment = 64;
/// The most components a stored array may have (vrf stores 1, 3 and 9).
constexpr std::uint32_t kMaxComponents = 64;
/// Bytes per parallel checksum (and copy) block.
constexpr std::size_t kChecksumBlock = std::size_t{8} << 20;

enum class SectionKind : std::uint32_t {
  Points = 1,          ///< float32, 3 per node.
  Cells = 2,           ///< uint32, 8 per cell.
  NeighbourCells = 3,  ///< uint32, 6 per cell.
  NeighbourFaces = 4,  ///< uint8, 6 per cell.
  PointArray = 5,      ///< float32, `components` per node.
};

const char* kindName(SectionKind kind) {
  switch (kind) {
    case SectionKind::Points: return "points";
    case SectionKind::Cells: return "cells";
    case SectionKind::NeighbourCells: return "neighbour cells";
    case SectionKind::NeighbourFaces: return "neighbour faces";
    case SectionKind::PointArray: return "point array";
  }
  return "?";
}

struct Section {
  SectionKind kind = SectionKind::Points;
  std::uint32_t components = 0;
  std::string name;  ///< Array name (point arrays), else empty.
  std::uint64_t offset = 0, bytes = 0;
  std::uint32_t crc = 0;
  const void* data = nullptr;  ///< Writer only: the bytes in memory.
};

/// The CRC-32 of `size` bytes from the CRCs of its kChecksumBlock-byte blocks, combined in order.
std::uint32_t combineBlockCrcs(const std::vector<std::uint32_t>& crcs, std::size_t size) {
  uLong crc = crc32(0L, Z_NULL, 0);
  for (std::size_t b = 0; b < crcs.size(); ++b) {
    const std::size_t length = std::min(kChecksumBlock, size - b * kChecksumBlock);
    crc = crc32_combine(crc, crcs[b], static_cast<z_off_t>(length));
  }
  return static_cast<std::uint32_t>(crc);
}

/// CRC-32 (zlib's polynomial) of `size` bytes, in parallel blocks combined in order: the same
/// value for any thread count.
std::uint32_t blockCrc(const void* data, std::size_t size) {
  const std::size_t blocks = (size + kChecksumBlock - 1) / kChecksumBlock;
  std::vector<std::uint32_t> crcs(blocks);
  parallelForChunks(blocks, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b) {
      const std::size_t offset = b * kChecksumBlock;
      const std::size_t length = std::min(kChecksumBlock, size - offset);
      const auto* source = static_cast<const unsigned char*>(data) + offset;
      crcs[b] = static_cast<std::uint32_t>(libdeflate_crc32(0, source, length));
    }
  });
  return combineBlockCrcs(crcs, size);
}

// --- header encoding: little-endian fixed-width fields, strings as u32 length + bytes --------

class HeaderWriter {
 public:
  void u32(std::uint32_t v) { put(v, 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void text(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes_.append(s);
  }
  std::string& bytes() { return bytes_; }

 private:
  void put(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes_.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
  }
  std::string bytes_;
};

class HeaderReader {
 public:
  HeaderReader(std::string_view bytes, std::string source) : bytes_(bytes), source_(std::move(source)) {}
  std::uint64_t u64(const char* what) { return get(8, what); }
  std::uint32_t u32(const char* what) { return static_cast<std::uint32_t>(get(4, what)); }
  std::string text(const char* what) {
    const std::uint32_t length = u32(what);
    if (length > bytes_.size() - position_) fail(what, "is longer than the header");
    std::string s(bytes_.substr(position_, length));
    position_ += length;
    return s;
  }
  std::size_t position() const { return position_; }
  [[noreturn]] void fail(const std::string& place, const std::string& what) const {
    throwInputError(source_, "header: " + place, what);
  }

 private:
  std::uint64_t get(std::size_t n, const char* what) {
    if (n > bytes_.size() - position_) fail(what, "the header ends early");
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= std::uint64_t{static_cast<unsigned char>(bytes_[position_ + i])} << (8 * i);
    position_ += n;
    return v;
  }
  std::string_view bytes_;
  std::string source_;
  std::size_t position_ = 0;
};

std::uint32_t readLe32(std::string_view bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= std::uint32_t{static_cast<unsigned char>(bytes[at + i])} << (8 * i);
  return v;
}

std::uint64_t alignUp(std::uint64_t value) { return (value + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment; }

/// Element size and element count a section of `kind` must have.
std::uint64_t elementBytes(SectionKind kind) {
  return kind == SectionKind::NeighbourFaces ? 1 : 4;
}
std::uint64_t expectedElements(SectionKind kind, std::uint32_t components, std::uint64_t nodes, std::uint64_t cells) {
  switch (kind) {
    case SectionKind::Points: return nodes * 3;
    case SectionKind::Cells: return cells * 8;
    case SectionKind::NeighbourCells:
    case SectionKind::NeighbourFaces: return cells * 6;
    case SectionKind::PointArray: return nodes * components;
  }
  return 0;
}

/// The sections of `contents` in file order, with their bytes in memory (offsets not yet set).
std::vector<Section> sectionsOf(const PreparedCacheContents& contents) {
  const mesh::HexMesh& mesh = contents.mesh;
  std::vector<Section> sections;
  sections.push_back({SectionKind::Points, 3, "", 0, mesh.points.size() * sizeof(Vec3f), 0, mesh.points.data()});
  sections.push_back({SectionKind::Cells, 8, "", 0, mesh.cells.size() * sizeof(mesh::Hex), 0, mesh.cells.data()});
  if (!contents.neighbourCells.empty()) {
    sections.push_back({SectionKind::NeighbourCells, 6, "", 0, contents.neighbourCells.size() * sizeof(mesh::CellId), 0,
                        contents.neighbourCells.data()});
    sections.push_back({SectionKind::NeighbourFaces, 6, "", 0, contents.neighbourFaces.size(), 0,
                        contents.neighbourFaces.data()});
  }
  for (const mesh::DataArray& array : mesh.pointData.arrays())
    sections.push_back({SectionKind::PointArray, static_cast<std::uint32_t>(array.components), array.name, 0,
                        array.values.size() * sizeof(float), 0, array.values.data()});
  return sections;
}

std::string encodeHeader(const PreparedCacheHeader& header, const std::vector<Section>& sections) {
  HeaderWriter body;
  body.text(header.vrfVersion);
  body.u32(static_cast<std::uint32_t>(header.sources.size()));
  for (const SourceFileStamp& stamp : header.sources) {
    body.text(stamp.path);
    body.u64(stamp.size);
    body.u64(static_cast<std::uint64_t>(stamp.mtimeNs));
  }
  body.text(header.velocityArray);
  body.text(header.gradientArray);
  body.u64(header.nodes);
  body.u64(header.cells);
  body.u32(static_cast<std::uint32_t>(header.derivedValues.size()));
  for (const auto& [name, value] : header.derivedValues) {
    body.text(name);
    body.u64(std::bit_cast<std::uint64_t>(value));
  }
  body.u32(static_cast<std::uint32_t>(sections.size()));
  for (const Section& s : sections) {
    body.u32(static_cast<std::uint32_t>(s.kind));
    body.u32(s.components);
    body.text(s.name);
    body.u64(s.offset);
    body.u64(s.bytes);
    body.u32(s.crc);
    body.u32(0);
  }
  HeaderWriter fixed;
  fixed.bytes().append(kPreparedCacheMagic);
  fixed.u32(kPreparedCacheFormatVersion);
  fixed.u32(static_cast<std::uint32_t>(kFixedHeaderBytes + body.bytes().size()));
  fixed.u32(static_cast<std::uint32_t>(libdeflate_crc32(0, body.bytes().data(), body.bytes().size())));
  fixed.u32(0);
  return fixed.bytes() + body.bytes();
}

struct ParsedHeader {
  PreparedCacheHeader header;
  std::uint64_t headerBytes = 0;
  std::vector<Section> sections;
};

ParsedHeader parseHeader(std::string_view bytes, std::uint64_t fileSize, const std::string& source) {
  if (bytes.size() > fileSize) bytes = bytes.substr(0, fileSize);
  const std::size_t magicBytes = std::min(bytes.size(), kPreparedCacheMagic.size());
  if (bytes.substr(0, magicBytes) != kPreparedCacheMagic.substr(0, magicBytes))
    throwInputError(source, "header", "not a vrf prepared-data cache (no VRFCACHE magic)");
  if (bytes.size() < kFixedHeaderBytes)
    throwInputError(source, "header", "truncated: " + std::to_string(fileSize) + " bytes, not even the header");
  const std::uint32_t version = readLe32(bytes, 8);
  if (version != kPreparedCacheFormatVersion)
    throwInputError(source, "header", "cache format version " + std::to_string(version) + "; this vrf reads version " +
                                          std::to_string(kPreparedCacheFormatVersion) + " (run vrf prepare again)");
  const std::uint64_t headerBytes = readLe32(bytes, 12);
  if (headerBytes < kFixedHeaderBytes || headerBytes > kMaxHeaderBytes)
    throwInputError(source, "header", "declares an impossible header length of " + std::to_string(headerBytes) + " bytes");
  if (headerBytes > bytes.size())
    throwInputError(source, "header", "truncated: the header needs " + std::to_string(headerBytes) + " bytes, the file has " +
                                          std::to_string(fileSize));
  const std::string_view body = bytes.substr(kFixedHeaderBytes, headerBytes - kFixedHeaderBytes);
  if (static_cast<std::uint32_t>(libdeflate_crc32(0, body.data(), body.size())) != readLe32(bytes, 16))
    throwInputError(source, "header", "checksum mismatch (the cache is corrupt)");

  if (readLe32(bytes, 20) != 0) throwInputError(source, "header", "reserved bytes are not zero (the cache is corrupt)");

  ParsedHeader parsed;
  parsed.headerBytes = headerBytes;
  PreparedCacheHeader& h = parsed.header;
  HeaderReader in(body, source);
  h.vrfVersion = in.text("vrf version");
  const std::uint32_t sourceCount = in.u32("source count");
  if (sourceCount > body.size()) in.fail("sources", "declares " + std::to_string(sourceCount) + " source files");
  for (std::uint32_t i = 0; i < sourceCount; ++i) {
    SourceFileStamp stamp;
    stamp.path = in.text("source path");
    stamp.size = in.u64("source size");
    stamp.mtimeNs = static_cast<std::int64_t>(in.u64("source time"));
    h.sources.push_back(std::move(stamp));
  }
  h.velocityArray = in.text("velocity array");
  h.gradientArray = in.text("gradient array");
  h.nodes = in.u64("node count");
  h.cells = in.u64("cell count");
  if (h.nodes > mesh::kMaxNodes) in.fail("node count", std::to_string(h.nodes) + " nodes, more than a mesh may hold");
  if (h.cells > mesh::kMaxCells) in.fail("cell count", std::to_string(h.cells) + " cells, more than a mesh may hold");
  const std::uint32_t derivedCount = in.u32("derived value count");
  if (derivedCount > body.size()) in.fail("derived values", "declares " + std::to_string(derivedCount) + " values");
  for (std::uint32_t i = 0; i < derivedCount; ++i) {
    std::string name = in.text("derived value name");
    const double value = std::bit_cast<double>(in.u64("derived value"));
    if (name.empty()) in.fail("derived value " + std::to_string(i), "a value without a name");
    for (const auto& [seen, _] : h.derivedValues)
      if (seen == name) in.fail("derived value '" + name + "'", "appears twice");
    h.derivedValues.emplace_back(std::move(name), value);
  }
  const std::uint32_t sectionCount = in.u32("section count");
  if (sectionCount > body.size()) in.fail("sections", "declares " + std::to_string(sectionCount) + " sections");
  std::array<int, 6> seen{};
  std::set<std::string> names;
  std::uint64_t end = alignUp(headerBytes);
  for (std::uint32_t i = 0; i < sectionCount; ++i) {
    Section s;
    const std::uint32_t kind = in.u32("section kind");
    if (kind < 1 || kind > 5) in.fail("section " + std::to_string(i), "unknown section kind " + std::to_string(kind));
    s.kind = static_cast<SectionKind>(kind);
    s.components = in.u32("section components");
    s.name = in.text("section name");
    s.offset = in.u64("section offset");
    s.bytes = in.u64("section bytes");
    s.crc = in.u32("section checksum");
    (void)in.u32("section reserved");
    const std::string place = std::string("section ") + std::to_string(i) + " (" + kindName(s.kind) +
                              (s.name.empty() ? "" : " '" + s.name + "'") + ")";
    ++seen[kind];
    if (s.kind == SectionKind::PointArray) {
      if (s.components < 1 || s.components > kMaxComponents)
        in.fail(place, std::to_string(s.components) + " components (1 to " + std::to_string(kMaxComponents) + " allowed)");
      if (s.name.empty()) in.fail(place, "a point array without a name");
      if (!names.insert(s.name).second) in.fail(place, "a second array of that name");
      h.pointArrays.push_back(s.name);
    } else if (seen[kind] > 1) {
      in.fail(place, "appears twice");
    }
    const std::uint64_t expected = expectedElements(s.kind, s.components, h.nodes, h.cells) * elementBytes(s.kind);
    if (s.bytes != expected)
      in.fail(place, std::to_string(s.bytes) + " bytes, but " + std::to_string(h.nodes) + " nodes and " +
                         std::to_string(h.cells) + " cells need " + std::to_string(expected));
    if (s.offset != alignUp(end))
      in.fail(place, "offset " + std::to_string(s.offset) + " is not the next 64-byte boundary after the previous data");
    if (s.offset > fileSize || s.bytes > fileSize - s.offset)
      throwInputError(source, place, "truncated: the section ends at byte " + std::to_string(s.offset + s.bytes) +
                                         ", the file has " + std::to_string(fileSize));
    end = s.offset + s.bytes;
    parsed.sections.push_back(std::move(s));
  }
  if (in.position() != body.size()) in.fail("end", "bytes after the last section entry");
  if (seen[1] != 1 || seen[2] != 1) in.fail("sections", "the points or the cells are missing");
  if (seen[3] != seen[4]) in.fail("sections", "the face table has only one of its two sections");
  h.hasFaceTopology = seen[3] == 1;
  if (end != fileSize)
    throwInputError(source, "end", std::to_string(fileSize - std::min(end, fileSize)) + " bytes after the last section");
  const auto arrayComponents = [&](const std::string& name) -> std::uint32_t {
    for (const Section& s : parsed.sections)
      if (s.kind == SectionKind::PointArray && s.name == name) return s.components;
    return 0;
  };
  if (!h.velocityArray.empty() && arrayComponents(h.velocityArray) != 3)
    in.fail("velocity array", "'" + h.velocityArray + "' is not a stored 3-component array");
  if (const std::uint32_t c = arrayComponents(std::string(kCachedGradientName)); c != 0 && c != 9)
    in.fail("gradient", "the stored gradient has " + std::to_string(c) + " components, not 9");
  return parsed;
}

/// Copies `length` bytes at `offset` of the cache into `to`: from memory, or from the file.
using ReadCacheBytes = std::function<void(std::uint64_t offset, std::size_t length, void* to)>;

/// First cell of `cells` (numbered from `firstCell`) that names a node >= `nodes`, or SIZE_MAX.
std::size_t firstCellPastNodes(const mesh::Hex* cells, std::size_t count, std::size_t firstCell, std::uint64_t nodes) {
  for (std::size_t c = 0; c < count; ++c)
    for (const mesh::NodeId n : cells[c])
      if (n >= nodes) return firstCell + c;
  return std::numeric_limits<std::size_t>::max();
}

/// Reads section `s` into `out` in parallel blocks, each checksummed while it is still in the
/// processor's cache, and for the cells each node id checked against `nodes` in the same pass.
/// The storage is advised into huge pages before its first touch (a fault per 4 KiB page costs
/// seconds on a virtual machine for gigabytes), and the bytes are read with pread rather than
/// copied out of a mapping, whose pages would fault in a second time.
template <class T>
void readSection(const ReadCacheBytes& read, const Section& s, std::vector<T>& out, std::uint64_t nodes,
                 const std::string& source) {
  static_assert(kChecksumBlock % sizeof(mesh::Hex) == 0, "a block holds whole cells");
  resizeInHugePages(out, s.bytes / sizeof(T));
  auto* data = reinterpret_cast<unsigned char*>(out.data());
  const std::size_t size = s.bytes;
  const std::size_t blocks = (size + kChecksumBlock - 1) / kChecksumBlock;
  std::vector<std::uint32_t> crcs(blocks);
  std::vector<std::size_t> badCells(blocks, std::numeric_limits<std::size_t>::max());
  parallelForChunks(blocks, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b) {
      const std::size_t offset = b * kChecksumBlock;
      const std::size_t length = std::min(kChecksumBlock, size - offset);
      read(s.offset + offset, length, data + offset);
      crcs[b] = static_cast<std::uint32_t>(libdeflate_crc32(0, data + offset, length));
      if constexpr (std::is_same_v<T, mesh::Hex>)
        badCells[b] = firstCellPastNodes(reinterpret_cast<const mesh::Hex*>(data + offset), length / sizeof(T),
                                         offset / sizeof(T), nodes);
    }
  });
  if (combineBlockCrcs(crcs, size) != s.crc)
    throwInputError(source, std::string(kindName(s.kind)) + (s.name.empty() ? "" : " '" + s.name + "'"),
                    "checksum mismatch (the cache is corrupt)");
  // Node ids index the points: one out of range would read outside them.
  const std::size_t bad = *std::min_element(badCells.begin(), badCells.end());
  if (bad != std::numeric_limits<std::size_t>::max())
    throwInputError(source, "cells", "cell " + std::to_string(bad) + " names a node past the " + std::to_string(nodes) +
                                         " nodes");
}

/// Everything after the header: the memory budget, the zero padding, every section.
PreparedCacheContents decodeSections(const ParsedHeader& parsed, const ReadCacheBytes& read, const std::string& source,
                                     std::uint64_t memoryBudgetBytes) {
  MemoryEstimate memory(memoryBudgetBytes, source);
  for (const Section& s : parsed.sections) memory.add(s.bytes, kindName(s.kind), "the section");

  // The padding before each section is zero as written: a flipped bit there is corruption too.
  std::uint64_t previousEnd = parsed.headerBytes;
  for (const Section& s : parsed.sections) {
    std::array<char, kSectionAlignment> padding{};
    const std::uint64_t length = s.offset - previousEnd;
    if (length > padding.size()) throw InternalError("prepared cache: a section's offset was not checked");
    read(previousEnd, length, padding.data());
    if (std::string_view(padding.data(), length).find_first_not_of('\0') != std::string_view::npos)
      throwInputError(source, kindName(s.kind), "the padding before the section is not zero (the cache is corrupt)");
    previousEnd = s.offset + s.bytes;
  }

  PreparedCacheContents contents;
  contents.header = parsed.header;
  mesh::HexMesh& mesh = contents.mesh;
  const std::uint64_t nodes = parsed.header.nodes;
  for (const Section& s : parsed.sections) {
    switch (s.kind) {
      case SectionKind::Points: readSection(read, s, mesh.points, nodes, source); break;
      case SectionKind::Cells: readSection(read, s, mesh.cells, nodes, source); break;
      case SectionKind::NeighbourCells: readSection(read, s, contents.neighbourCells, nodes, source); break;
      case SectionKind::NeighbourFaces: readSection(read, s, contents.neighbourFaces, nodes, source); break;
      case SectionKind::PointArray: {
        mesh::DataArray array;
        array.name = s.name;
        array.components = static_cast<int>(s.components);
        readSection(read, s, array.values, nodes, source);
        mesh.pointData.add(std::move(array));
        break;
      }
    }
  }
  return contents;
}

/// A cache file open for pread; closed when it goes.
class CacheFile {
 public:
  explicit CacheFile(const std::filesystem::path& path) : source_(path.string()) {
    requireRegularFile(path);
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throwInputError(source_, "", std::string("cannot open: ") + std::strerror(errno));
    struct stat status {};
    if (::fstat(fd_, &status) != 0) {
      const int error = errno;
      ::close(fd_);
      throwInputError(source_, "", std::string("cannot open: ") + std::strerror(error));
    }
    size_ = static_cast<std::uint64_t>(status.st_size);
  }
  ~CacheFile() { ::close(fd_); }
  CacheFile(const CacheFile&) = delete;
  CacheFile& operator=(const CacheFile&) = delete;

  std::uint64_t size() const { return size_; }

  /// Exactly `length` bytes at `offset`; InputError if the file fails or ends before them.
  void read(std::uint64_t offset, std::size_t length, void* to) const {
    auto* out = static_cast<char*>(to);
    while (length > 0) {
      const ::ssize_t got = ::pread(fd_, out, length, static_cast<::off_t>(offset));
      if (got < 0) {
        if (errno == EINTR) continue;
        throwInputError(source_, "byte " + std::to_string(offset), std::string("cannot read: ") + std::strerror(errno));
      }
      if (got == 0)
        throwInputError(source_, "byte " + std::to_string(offset), "truncated: the file ended while it was read");
      out += got;
      offset += static_cast<std::uint64_t>(got);
      length -= static_cast<std::size_t>(got);
    }
  }

  /// The header's bytes: the file's first kMaxHeaderBytes (all of a smaller file).
  std::string head() const {
    std::string bytes(static_cast<std::size_t>(std::min(size_, kMaxHeaderBytes)), '\0');
    read(0, bytes.size(), bytes.data());
    return bytes;
  }

 private:
  std::string source_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

std::int64_t mtimeNanoseconds(const struct stat& status) {
  return static_cast<std::int64_t>(status.st_mtim.tv_sec) * 1000000000 + status.st_mtim.tv_nsec;
}

}  // namespace

bool isPreparedCachePath(const std::filesystem::path& path) { return lowerExtension(path) == ".vrfcache"; }

SourceFileStamp stampSourceFile(const std::filesystem::path& path) {
  struct stat status {};
  if (::stat(path.c_str(), &status) != 0)
    throwInputError(path.string(), "", std::string("cannot open: ") + std::strerror(errno));
  std::error_code error;
  std::filesystem::path absolute = std::filesystem::absolute(path, error);
  return {(error ? path : absolute.lexically_normal()).string(), static_cast<std::uint64_t>(status.st_size),
          mtimeNanoseconds(status)};
}

void writePreparedCache(const PreparedCacheContents& contents, AtomicOutputFile& out) {
  PreparedCacheHeader header = contents.header;
  header.nodes = contents.mesh.nodeCount();
  header.cells = contents.mesh.cellCount();
  header.hasFaceTopology = !contents.neighbourCells.empty();
  header.pointArrays.clear();
  for (const mesh::DataArray& array : contents.mesh.pointData.arrays()) header.pointArrays.push_back(array.name);
  if (header.hasFaceTopology && (contents.neighbourCells.size() != header.cells * 6 ||
                                 contents.neighbourFaces.size() != header.cells * 6))
    throw InternalError("writePreparedCache: the face table does not match the cells");
  std::vector<Section> sections = sectionsOf(contents);
  for (Section& s : sections) s.crc = blockCrc(s.data, s.bytes);
  // The header's length does not depend on the offsets (fixed-width fields): encode once to
  // learn it, then place the sections after it.
  std::uint64_t offset = alignUp(encodeHeader(header, sections).size());
  for (Section& s : sections) {
    s.offset = offset;
    offset = alignUp(offset + s.bytes);
  }
  const std::string head = encodeHeader(header, sections);
  out.write(head);
  std::uint64_t written = head.size();
  static constexpr std::array<char, kSectionAlignment> kZeros{};
  for (const Section& s : sections) {
    out.write(std::string_view(kZeros.data(), s.offset - written));
    out.write(std::span<const std::byte>(static_cast<const std::byte*>(s.data), s.bytes));
    written = s.offset + s.bytes;
  }
}

PreparedCacheHeader parsePreparedCacheHeader(std::string_view bytes, std::uint64_t fileSize, const std::string& source) {
  return parseHeader(bytes, fileSize, source).header;
}

void checkPreparedCacheFresh(const PreparedCacheHeader& header, const std::string& source) {
  if (header.vrfVersion != VRF_VERSION_STRING)
    throwInputError(source, "header", "stale: written by vrf " + header.vrfVersion + ", this is vrf " VRF_VERSION_STRING +
                                          " (run vrf prepare again)");
  for (const SourceFileStamp& stamp : header.sources) {
    struct stat status {};
    if (::stat(stamp.path.c_str(), &status) != 0)
      throwInputError(source, "source", "the cache's source " + stamp.path + " is gone (" + std::strerror(errno) +
                                            "); a cache is used only while its source is unchanged");
    if (static_cast<std::uint64_t>(status.st_size) != stamp.size || mtimeNanoseconds(status) != stamp.mtimeNs)
      throwInputError(source, "source", "stale: " + stamp.path + " changed since the cache was prepared (size " +
                                            std::to_string(stamp.size) + " -> " + std::to_string(status.st_size) +
                                            " bytes, or its modification time); run vrf prepare again");
  }
}

PreparedCacheContents decodePreparedCache(std::string_view bytes, const std::string& source,
                                          std::uint64_t memoryBudgetBytes) {
  const ParsedHeader parsed = parseHeader(bytes, bytes.size(), source);
  return decodeSections(
      parsed, [&](std::uint64_t offset, std::size_t length, void* to) { std::memcpy(to, bytes.data() + offset, length); },
      source, memoryBudgetBytes);
}

PreparedCacheContents readPreparedCache(const std::filesystem::path& path, const ReadLimits& limits) {
  const CacheFile file(path);
  const ParsedHeader parsed = parseHeader(file.head(), file.size(), path.string());
  checkPreparedCacheFresh(parsed.header, path.string());
  return decodeSections(
      parsed, [&](std::uint64_t offset, std::size_t length, void* to) { file.read(offset, length, to); }, path.string(),
      limits.memoryBudgetBytes);
}

PreparedCacheHeader readPreparedCacheHeader(const std::filesystem::path& path) {
  const CacheFile file(path);
  return parseHeader(file.head(), file.size(), path.string()).header;
}

}  // namespace vrf::io
