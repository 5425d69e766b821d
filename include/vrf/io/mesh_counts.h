#pragma once
/// \file The node and cell counts a mesh file declares in its head, read without loading the
/// mesh: a frame sequence checks every timestep against the first file before rendering, and
/// the legacy reader checks the 32-bit limits before it reads the file into memory.

#include <cstdint>
#include <filesystem>
#include <optional>

namespace vrf::io {

struct MeshCounts {
  /// nullopt where the head does not say (an unreadable file, a count past the head, a binary
  /// legacy file's CELLS after its first binary block).
  std::optional<std::uint64_t> nodes;
  std::optional<std::uint64_t> cells;
};

/// How many bytes of a file the peek reads at most (a .pvtu's own list is read whole).
inline constexpr std::size_t kPeekHeadBytes = 1u << 20;

/// .vtu: the first `<Piece NumberOfPoints= NumberOfCells=>`; legacy .vtk: the `POINTS n` and
/// `CELLS n` lines of the head (a BINARY file stops at its first binary block); .pvtu: the sum
/// over its pieces' heads (nullopt if any piece's is). Never throws: what cannot be read is
/// left to the reader, which reports it with its context.
MeshCounts peekMeshCounts(const std::filesystem::path& path);

}  // namespace vrf::io
