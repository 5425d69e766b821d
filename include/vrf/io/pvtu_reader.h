#pragma once
/// \file Parallel VTK ".pvtu": an XML list of .vtu pieces (paths relative to the .pvtu).

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/mesh/hex_mesh.h"

namespace vrf::io {

/// The piece files a .pvtu names, resolved against its directory, in file order.
/// `bytes` is the .pvtu text, `path` its location (for resolution and messages).
std::vector<std::filesystem::path> parsePvtuPieceList(std::string_view bytes, const std::filesystem::path& path);

/// Reads every piece and merges them into one mesh. Nodes that pieces repeat on shared faces are
/// merged: by the "GlobalNodeIds" point array when every piece has one, else by exact coordinates.
mesh::HexMesh readPvtu(const std::filesystem::path& path);

/// Merges pieces (in order) into one mesh, as readPvtu does. Point and cell arrays must agree in
/// name and component count across pieces; `source` names the set in errors.
mesh::HexMesh mergePieces(std::vector<mesh::HexMesh> pieces, const std::string& source);

}  // namespace vrf::io
