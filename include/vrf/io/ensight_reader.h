#pragma once
/// \file EnSight Gold reader (what foamToEnsight, Fluent, STAR-CCM+ and Code_Saturne export): a
/// `.case` (ensight_case.h) naming a geometry file and variable files, C Binary (either byte
/// order, found from the first part number) or ASCII.
///
/// Geometry: every part lists its own coordinates (all x, then all y, then all z) and element
/// blocks whose connectivity indexes those coordinates from 1; node and element ids (`given`,
/// `ignore`) are labels only and are skipped. A part with 3-D elements is a piece of the mesh:
/// its `hexa8` cells are kept (EnSight's hexa8 node order is VTK_HEXAHEDRON's), its 0-D to 2-D
/// elements skipped with a note, and any other 3-D element (tetra4, penta6, pyramid5, hexa20,
/// nfaced, ...) counted: the mesh is then rejected with the count per type, as VTK files are.
/// Parts without 3-D elements (the boundary patches solvers write as quad4/tria3 parts) are
/// skipped with a note; ghost elements (`g_` types) too. Structured parts (`block`) are refused.
/// The pieces are merged as `.pvtu` pieces are (mesh/node_merge.h): nodes a part repeats on the
/// faces it shares with an earlier part become one node, so the face walk crosses between parts.
///
/// Variables: `scalar`/`vector per node` become point arrays, `per element` cell arrays, named by
/// the case's description; `undef` values become NaN (validation reports them); `partial`
/// blocks are refused.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/io/ensight_case.h"
#include "vrf/io/read_limits.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::io {

/// One part of a geometry file, as variable files need it to find their values.
struct EnsightPart {
  struct Block {
    std::string type;          ///< "hexa8", "quad4", ...
    std::uint64_t count = 0;   ///< Elements in the block.
    std::uint64_t firstCell = 0;  ///< hexa8 blocks: index of the block's first cell in the piece.
  };
  int number = 0;
  std::string description;
  std::uint64_t nodes = 0;
  std::vector<Block> blocks;
  /// Index into EnsightGeometry::pieces of the part's hexahedra, or -1 for a skipped part.
  int piece = -1;
};

struct EnsightGeometry {
  std::vector<mesh::HexMesh> pieces;  ///< One per volume part, in file order, not yet merged.
  std::vector<EnsightPart> parts;
  std::vector<std::string> notes;     ///< "<file>: part N "name": ... skipped", one per skip.
  bool binary = false;
};

/// Parses a geometry file's bytes; `source` names it in errors. Counts are checked against the
/// bytes left before anything is allocated, and what is allocated is charged to `memory`.
/// InputError "<source>: byte N|line N: <what>" for any defect, Fortran binary files and
/// structured parts; "<source>: elements: ..." with the count per type for 3-D elements other
/// than hexa8.
EnsightGeometry parseEnsightGeometry(std::string_view bytes, const std::string& source, MemoryEstimate& memory);

/// Parses a variable file's bytes (in the geometry's encoding) and adds it to the pieces as a
/// point array (per node) or cell array (per element) named `name`. Every volume part must have
/// values; skipped parts' values are skipped. InputError for an unknown part, a block type the
/// part does not have, a part listed twice, truncated values.
void parseEnsightVariable(std::string_view bytes, const std::string& source, EnsightVariableKind kind,
                          const std::string& name, EnsightGeometry& geometry, MemoryEstimate& memory);

/// The pieces merged into one mesh (shared nodes by exact coordinates), or an empty mesh when
/// the geometry has no volume part.
mesh::HexMesh mergeEnsightPieces(EnsightGeometry geometry, const std::string& source);

struct EnsightMesh {
  mesh::HexMesh mesh;
  std::vector<std::string> notes;  ///< The case's and the geometry's skips, one line each.
  bool binary = false;
  double time = 0.0;  ///< The step's time value.
};

/// Reads step `step` (0-based; see listEnsightSteps) of the case at `path`: its geometry and
/// every variable it reads, each file a regular file inside the case's folder (unless
/// `limits.allowOutsidePieces`), the files sharing `limits.memoryBudgetBytes`. Errors from a
/// file name the .case first: "<case>: <file>: <place>: <what>".
EnsightMesh readEnsight(const std::filesystem::path& path, std::uint64_t step = 0,
                        const ReadLimits& limits = defaultReadLimits());

}  // namespace vrf::io
