#pragma once
/// \file Internal to the VTK legacy reader: the structured DATASET kinds (STRUCTURED_GRID,
/// RECTILINEAR_GRID, STRUCTURED_POINTS), their geometry keywords (DIMENSIONS, X_COORDINATES,
/// Y_COORDINATES, Z_COORDINATES, ORIGIN, SPACING, ASPECT_RATIO) and the conversion of the whole
/// grid into hexahedra (structured_grid.h). The attribute sections are read by the legacy parser
/// itself, as for UNSTRUCTURED_GRID.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "legacy_cursor.h"
#include "vrf/core/types.h"
#include "vrf/io/read_limits.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::io::legacy {

enum class Dataset { UnstructuredGrid, StructuredGrid, RectilinearGrid, StructuredPoints };

/// The DATASET name (case-insensitive) as a Dataset; nullopt for any other (POLYDATA, ...).
std::optional<Dataset> parseDataset(std::string_view name);

/// The geometry of a structured legacy dataset, read keyword by keyword.
class StructuredGeometry {
 public:
  StructuredGeometry(Dataset dataset, std::string source) : dataset_(dataset), source_(std::move(source)) {}

  /// Reads the structured geometry keyword `keyword` (just read from `cursor`) and returns true,
  /// or returns false when it is not one of this dataset's (POINTS is the parser's own).
  /// DIMENSIONS is checked at once (checkGridDimensions: 2-D grids and 32-bit overflow refused).
  bool readKeyword(std::string_view keyword, Cursor& cursor);

  /// The keywords readKeyword accepts, for the parser's "unknown keyword" message.
  const char* keywords() const;

  /// True for STRUCTURED_GRID, whose node positions are a POINTS section.
  bool storesPoints() const { return dataset_ == Dataset::StructuredGrid; }
  bool haveDimensions() const { return haveDimensions_; }
  std::uint64_t nodeCount() const;
  std::uint64_t cellCount() const;

  /// The hexahedra of the grid: `points` are the POINTS of a STRUCTURED_GRID (ignored for the
  /// others, whose node positions come from the coordinates or origin and spacing). Arrays
  /// named vtkGhostType blank cells as structured_grid.h says and are not passed on.
  mesh::HexMesh build(std::vector<Vec3f> points, mesh::FieldSet pointData, mesh::FieldSet cellData,
                      const Cursor& cursor, const std::string& source, MemoryEstimate& memory) const;

 private:
  Vec3d readVector(std::string_view what, Cursor& cursor) const;

  Dataset dataset_;
  std::string source_;
  std::array<std::uint64_t, 3> dims_{0, 0, 0};
  bool haveDimensions_ = false;
  std::size_t dimensionsPos_ = 0;
  std::array<std::vector<float>, 3> coordinates_;
  std::array<bool, 3> haveCoordinates_{false, false, false};
  Vec3d origin_ = Vec3d::Zero();
  Vec3d spacing_ = Vec3d::Ones();
};

}  // namespace vrf::io::legacy
