#include "legacy_structured.h"

#include <charconv>
#include <cmath>
#include <utility>

#include "vrf/core/error.h"
#include "vrf/io/structured_grid.h"

namespace vrf::io::legacy {

std::optional<Dataset> parseDataset(std::string_view name) {
  if (equalsIgnoreCase(name, "UNSTRUCTURED_GRID")) return Dataset::UnstructuredGrid;
  if (equalsIgnoreCase(name, "STRUCTURED_GRID")) return Dataset::StructuredGrid;
  if (equalsIgnoreCase(name, "RECTILINEAR_GRID")) return Dataset::RectilinearGrid;
  if (equalsIgnoreCase(name, "STRUCTURED_POINTS")) return Dataset::StructuredPoints;
  return std::nullopt;
}

const char* StructuredGeometry::keywords() const {
  switch (dataset_) {
    case Dataset::StructuredGrid:
      return "DIMENSIONS, POINTS, FIELD, POINT_DATA or CELL_DATA";
    case Dataset::RectilinearGrid:
      return "DIMENSIONS, X_COORDINATES, Y_COORDINATES, Z_COORDINATES, FIELD, POINT_DATA or CELL_DATA";
    default:
      return "DIMENSIONS, ORIGIN, SPACING, ASPECT_RATIO, FIELD, POINT_DATA or CELL_DATA";
  }
}

std::uint64_t StructuredGeometry::nodeCount() const { return dims_[0] * dims_[1] * dims_[2]; }

std::uint64_t StructuredGeometry::cellCount() const {
  return haveDimensions_ ? (dims_[0] - 1) * (dims_[1] - 1) * (dims_[2] - 1) : 0;
}

Vec3d StructuredGeometry::readVector(std::string_view what, Cursor& cursor) const {
  Vec3d value;
  // Header lines are text in BINARY files too: the three numbers are tokens.
  for (int axis = 0; axis < 3; ++axis) {
    const std::string_view token = cursor.requireToken(std::string(what) + " value");
    double number = 0.0;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), number);
    if (error != std::errc() || end != token.data() + token.size() || !std::isfinite(number))
      cursor.fail(std::string(what) + ": '" + std::string(token.substr(0, 40)) + "' is not a finite number");
    value[axis] = number;
  }
  return value;
}

bool StructuredGeometry::readKeyword(std::string_view keyword, Cursor& cursor) {
  const auto is = [&](std::string_view name) { return equalsIgnoreCase(keyword, name); };
  if (is("DIMENSIONS")) {
    if (haveDimensions_) cursor.fail("second DIMENSIONS");
    dimensionsPos_ = cursor.lastTokenStart();
    for (std::size_t axis = 0; axis < 3; ++axis) dims_[axis] = cursor.readCount("DIMENSIONS value");
    checkGridDimensions(dims_, source_, cursor.linePlace(dimensionsPos_));
    haveDimensions_ = true;
    return true;
  }
  if (dataset_ == Dataset::RectilinearGrid) {
    static constexpr std::array<std::string_view, 3> kNames{"X_COORDINATES", "Y_COORDINATES", "Z_COORDINATES"};
    for (std::size_t axis = 0; axis < 3; ++axis) {
      if (!is(kNames[axis])) continue;
      if (!haveDimensions_) cursor.fail(std::string(kNames[axis]) + " before DIMENSIONS");
      if (haveCoordinates_[axis]) cursor.fail("second " + std::string(kNames[axis]));
      const std::uint64_t count = cursor.readCount(std::string(kNames[axis]) + " count");
      if (count != dims_[axis])
        cursor.fail(std::string(kNames[axis]) + " holds " + std::to_string(count) + " values, DIMENSIONS says " +
                    std::to_string(dims_[axis]));
      const std::optional<LegacyType> type = parseLegacyType(cursor.requireToken(std::string(kNames[axis]) + " type"));
      if (!type) cursor.fail(std::string(kNames[axis]) + ": unknown data type");
      coordinates_[axis] = cursor.readValues<float>(*type, count, kNames[axis]);
      haveCoordinates_[axis] = true;
      return true;
    }
  }
  if (dataset_ == Dataset::StructuredPoints) {
    if (is("ORIGIN")) {
      origin_ = readVector("ORIGIN", cursor);
      return true;
    }
    if (is("SPACING") || is("ASPECT_RATIO")) {
      spacing_ = readVector(keyword, cursor);
      return true;
    }
  }
  return false;
}

mesh::HexMesh StructuredGeometry::build(std::vector<Vec3f> points, mesh::FieldSet pointData, mesh::FieldSet cellData,
                                        const Cursor& cursor, const std::string& source,
                                        MemoryEstimate& memory) const {
  const std::size_t end = cursor.position();
  if (!haveDimensions_) cursor.failAtLine(end, "missing DIMENSIONS");
  const std::uint64_t nodes = nodeCount();
  StructuredPiece piece;
  piece.extent.hi = {static_cast<std::int64_t>(dims_[0]) - 1, static_cast<std::int64_t>(dims_[1]) - 1,
                     static_cast<std::int64_t>(dims_[2]) - 1};
  const std::string place = cursor.linePlace(dimensionsPos_);
  if (dataset_ == Dataset::StructuredGrid) {
    if (points.size() != nodes)
      cursor.failAtLine(end, (points.empty() ? std::string("missing POINTS") : "POINTS holds " + std::to_string(points.size()) + " points") +
                                 ", DIMENSIONS declares " + std::to_string(nodes));
    piece.points = std::move(points);
  } else {
    memory.add(saturatingProduct(nodes, sizeof(Vec3f)), place, "the grid's points");
    piece.points.reserve(static_cast<std::size_t>(nodes));
    if (dataset_ == Dataset::RectilinearGrid) {
      static constexpr std::array<const char*, 3> kNames{"X_COORDINATES", "Y_COORDINATES", "Z_COORDINATES"};
      for (std::size_t axis = 0; axis < 3; ++axis)
        if (!haveCoordinates_[axis]) cursor.failAtLine(end, std::string("missing ") + kNames[axis]);
      for (const float z : coordinates_[2])
        for (const float y : coordinates_[1])
          for (const float x : coordinates_[0]) piece.points.emplace_back(x, y, z);
    } else {
      for (std::uint64_t k = 0; k < dims_[2]; ++k)
        for (std::uint64_t j = 0; j < dims_[1]; ++j)
          for (std::uint64_t i = 0; i < dims_[0]; ++i) {
            const Vec3d index(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
            piece.points.push_back((origin_ + spacing_.cwiseProduct(index)).cast<float>());
          }
    }
  }
  piece.pointGhost = takeGhostArray(pointData, source, "POINT_DATA");
  piece.cellGhost = takeGhostArray(cellData, source, "CELL_DATA");
  piece.pointData = std::move(pointData);
  piece.cellData = std::move(cellData);
  StructuredAssembly assembly(piece.extent, source, memory);
  assembly.add(std::move(piece), place, true);  // every buffer was charged as it was read
  return assembly.finish();
}

}  // namespace vrf::io::legacy
