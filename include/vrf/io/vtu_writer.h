#pragma once
/// \file Streaming VTK XML ".vtu" writer: appended raw binary, zlib-compressed blocks,
/// header_type UInt64. Arrays are produced chunk by chunk by callbacks, so a generator can write a
/// mesh larger than it could hold in memory; the HexMesh overload wraps a mesh in such callbacks.
/// The file is written atomically (temporary file, then rename). Because the XML header (with
/// the offsets) precedes the appended data and compressed sizes are only known afterwards, every
/// array is first encoded into a spool file beside the output, which is removed on success and
/// failure alike; peak memory is a few batches of blocks, whatever the mesh size.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "vrf/core/scalar_type.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf {
class AtomicOutputFile;
}  // namespace vrf

namespace vrf::io {

/// One array to write: `tuples` tuples of `components` values of type `type`.
struct VtuArray {
  std::string name;
  int components = 1;
  ScalarType type = ScalarType::Float32;
  std::uint64_t tuples = 0;
  /// Fills `out` with tuples [begin, end) as native-endian (little-endian) values of `type`;
  /// out.size() == (end - begin) * components * scalarSize(type). Called with increasing ranges.
  std::function<void(std::uint64_t begin, std::uint64_t end, std::span<std::byte> out)> fill;
};

/// A whole unstructured grid of hexahedra described by callbacks.
struct VtuGrid {
  std::uint64_t points = 0;
  std::uint64_t cells = 0;
  ScalarType pointType = ScalarType::Float32;  ///< Float32 or Float64.
  /// Fills xyz coordinates of points [begin, end) (3 values per point, of pointType).
  std::function<void(std::uint64_t begin, std::uint64_t end, std::span<std::byte> out)> fillPoints;
  /// Fills 8 node ids per cell for cells [begin, end), VTK_HEXAHEDRON order.
  std::function<void(std::uint64_t begin, std::uint64_t end, std::span<std::int64_t> out)> fillConnectivity;
  std::vector<VtuArray> pointData;
  std::vector<VtuArray> cellData;
};

/// How the appended data is encoded.
struct VtuWriteOptions {
  bool compress = true;             ///< zlib blocks (vtkZLibDataCompressor); false = raw.
  int compressionLevel = 1;         ///< zlib level 1..9; 1 is fast and still shrinks floats ~10-30 %.
  std::size_t blockBytes = 1u << 20;  ///< Uncompressed bytes per block, rounded down to whole tuples.
};

/// Writes `grid` to `path` atomically. Throws InputError naming the path on I/O failure.
void writeVtu(const VtuGrid& grid, const std::filesystem::path& path, const VtuWriteOptions& options = {});

/// Writes `grid` into `out`'s temporary (the spool of encoded arrays lives beside its target)
/// without committing: the caller commits, possibly together with other outputs (output_plan.h).
void writeVtu(const VtuGrid& grid, AtomicOutputFile& out, const VtuWriteOptions& options = {});

/// Describes a HexMesh as a VtuGrid (float32 points; float32 arrays, Float64 for arrays whose
/// sourceType is Float64; GlobalNodeIds as an Int64 point array if present).
/// The returned callbacks reference `mesh`, which must outlive the grid.
VtuGrid describeMesh(const mesh::HexMesh& mesh);

/// Writes a mesh: lossless for everything a HexMesh holds.
void writeVtu(const mesh::HexMesh& mesh, const std::filesystem::path& path, const VtuWriteOptions& options = {});
void writeVtu(const mesh::HexMesh& mesh, AtomicOutputFile& out, const VtuWriteOptions& options = {});

}  // namespace vrf::io
