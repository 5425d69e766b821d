#pragma once
/// \file Parallel VTK ".pvtu": an XML list of .vtu pieces (paths relative to the .pvtu), and the
/// merging of pieces that repeat the nodes on the faces they share.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/io/read_limits.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::io {

/// The piece files a .pvtu names (<Piece Source="..."/>), resolved against its directory, in
/// file order. `bytes` is the .pvtu text, `path` its location (for resolution and messages).
/// Throws InputError for malformed XML, a type other than PUnstructuredGrid, a Piece without
/// Source, no pieces at all, a piece named twice (after lexical normalisation), or, unless
/// `allowOutsidePieces`, a Source that is absolute or climbs out of the .pvtu's folder with "..".
std::vector<std::filesystem::path> parsePvtuPieceList(std::string_view bytes, const std::filesystem::path& path,
                                                      bool allowOutsidePieces = defaultReadLimits().allowOutsidePieces);

/// Reads every piece (parseVtu) and merges them into one mesh with mergePieces. Every error is
/// one line naming the .pvtu and the piece: a piece file that cannot be read (or is not a
/// regular file), and a malformed piece ("<pvtu>: piece 1: <piece>: <place>: <what>"). The
/// pieces share `limits.memoryBudgetBytes`: each may spend what the earlier ones left.
mesh::HexMesh readPvtu(const std::filesystem::path& path, const ReadLimits& limits = defaultReadLimits());

/// Merges pieces (in order) into one mesh, as readPvtu does. Nodes of a piece that match a node
/// of an earlier piece are merged: by "GlobalNodeIds" when every piece has them (the merged mesh
/// keeps them), else by exact coordinates (-0 equal to +0). Nodes within one piece never merge.
/// Output nodes are in order of first appearance and carry the first piece's point values; cells
/// and cell arrays are concatenated. Point and cell arrays must agree in name and component
/// count across pieces, else InputError; `source` names the set in errors.
mesh::HexMesh mergePieces(std::vector<mesh::HexMesh> pieces, const std::string& source);

}  // namespace vrf::io
