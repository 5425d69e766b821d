#pragma once
/// \file The prepared-data cache (`vrf prepare IN -o OUT.vrfcache`): one binary file holding what
/// a render would otherwise compute from IN before its first sample: the mesh's points and cells,
/// the point arrays the render samples (the velocity, its nodal gradient, a transfer function's
/// array) and the face-neighbour table of the face walk. The format is in docs/vrfcache.md:
/// a little-endian header (magic, format version, vrf version, the source files' paths, sizes and
/// modification times, then per section its kind, element count, byte offset and CRC-32), then the
/// sections, each at a 64-byte-aligned offset.
///
/// This module knows only the file: which arrays a scene needs and how the table becomes the face
/// walk's are decided in render/prepared_cache.h. Every count is checked against the file's size
/// and the memory budget before anything is allocated; a stale, corrupt or truncated cache is an
/// InputError "<cache>: <place>: <what>".

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "vrf/io/read_limits.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf {
class AtomicOutputFile;
}

namespace vrf::io {

/// The file's first eight bytes.
inline constexpr std::string_view kPreparedCacheMagic = "VRFCACHE";
/// The layout this vrf writes and reads; a cache of another version is refused (prepare again).
inline constexpr std::uint32_t kPreparedCacheFormatVersion = 2;
/// Point array under which the cache stores the prepared velocity gradient (9 components, the
/// render's J exactly), a name no file's own array is expected to take.
inline constexpr std::string_view kCachedGradientName = "vrf_cache_velocity_gradient";

/// True for a ".vrfcache" path (any case).
bool isPreparedCachePath(const std::filesystem::path& path);

/// One file the cache was prepared from, as it was then.
struct SourceFileStamp {
  std::string path;         ///< Absolute.
  std::uint64_t size = 0;   ///< Bytes.
  std::int64_t mtimeNs = 0; ///< Last modification, nanoseconds since the epoch.
};

/// The stamp of `path` now; InputError "<path>: cannot open: ..." when it cannot be examined.
SourceFileStamp stampSourceFile(const std::filesystem::path& path);

/// What a cache holds besides its arrays' bytes.
struct PreparedCacheHeader {
  std::uint32_t formatVersion = kPreparedCacheFormatVersion;
  std::string vrfVersion;
  std::vector<SourceFileStamp> sources;  ///< The mesh file first, then its pieces (io::meshFiles).
  std::string velocityArray;             ///< Name of the stored velocity; empty when none is stored.
  std::string gradientArray;             ///< The scene's input.gradient_array at prepare time ("": computed).
  std::uint64_t nodes = 0, cells = 0;
  bool hasFaceTopology = false;
  /// Names of the stored point arrays (velocity, kCachedGradientName, ...), in file order.
  std::vector<std::string> pointArrays;
  /// Numbers a render derives from the stored data before its first ray (the bounds, the default
  /// step, the calibration scales), by name, exactly as computed when the cache was prepared, so
  /// that a render takes them instead of passing over the data again. Which names exist is the
  /// render's business (render/prepared_cache.h); the header CRC covers them like the rest.
  std::vector<std::pair<std::string, double>> derivedValues;
};

/// Everything a cache holds, in memory.
struct PreparedCacheContents {
  PreparedCacheHeader header;  ///< nodes, cells, hasFaceTopology and pointArrays follow the data.
  mesh::HexMesh mesh;          ///< Points, cells and the stored point arrays only.
  std::vector<mesh::CellId> neighbourCells;  ///< 6 per cell (accel::FaceTopology), or empty.
  std::vector<std::uint8_t> neighbourFaces;  ///< 6 per cell, or empty.
};

/// Writes a cache into `out` (not committed; the caller commits). The header's counts and array
/// list are taken from the contents. InputError naming the target on a write failure.
void writePreparedCache(const PreparedCacheContents& contents, AtomicOutputFile& out);

/// Parses and checks the header of the cache whose first bytes (at least the header; the whole
/// file is best) are `bytes` and whose size is `fileSize`: magic, format version, header checksum,
/// and every section's kind, count and place against the counts and `fileSize`. `source` names
/// the cache in errors.
PreparedCacheHeader parsePreparedCacheHeader(std::string_view bytes, std::uint64_t fileSize, const std::string& source);

/// Refuses a stale cache: another vrf version wrote it, or a source file is gone or has another
/// size or modification time than when the cache was prepared.
void checkPreparedCacheFresh(const PreparedCacheHeader& header, const std::string& source);

/// Decodes the whole cache `bytes` (its header checked as by parsePreparedCacheHeader, freshness
/// not): each section's CRC-32 checked while it is copied out, every cell's node ids checked
/// against the node count, the memory budget checked before anything is allocated.
PreparedCacheContents decodePreparedCache(std::string_view bytes, const std::string& source,
                                          std::uint64_t memoryBudgetBytes);

/// Opens `path`, parses the header, checks freshness, then decodes as decodePreparedCache does,
/// reading each section with pread straight into its array: the render's way in.
PreparedCacheContents readPreparedCache(const std::filesystem::path& path, const ReadLimits& limits = defaultReadLimits());

/// Only the header of the cache at `path` (the sections are not read), for the checks a
/// render makes before it loads anything. Freshness is not checked here.
PreparedCacheHeader readPreparedCacheHeader(const std::filesystem::path& path);

}  // namespace vrf::io
