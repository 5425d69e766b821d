#pragma once
/// \file Validation on load: degenerate or inverted cells (non-positive Jacobian at a corner) and
/// NaN/Inf in coordinates or fields. Index ranges are checked earlier, by MeshBuilder.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "vrf/mesh/hex_mesh.h"

namespace vrf::mesh {

/// What to do when validation finds problems.
enum class ValidationPolicy {
  Error,  ///< Throw InputError describing the first problem and the counts (default).
  Warn,   ///< Keep the mesh; report counted warnings.
};

/// Relative size below which a corner Jacobian counts as degenerate: det <= kDegenerateJacobian·h³,
/// where h is the cell's longest edge.
inline constexpr double kDegenerateJacobian = 1e-12;

struct ArrayProblem {
  std::string name;
  bool pointArray = true;
  std::uint64_t nonFiniteValues = 0;
  std::uint64_t firstTuple = 0;
};

/// Counts and first occurrences of every problem found.
struct ValidationReport {
  std::uint64_t invertedCells = 0;      ///< Some corner Jacobian is negative.
  std::uint64_t degenerateCells = 0;    ///< Some corner Jacobian is ~0 (collapsed edge or face), none negative.
  std::uint64_t firstInvertedCell = 0;
  std::uint64_t firstDegenerateCell = 0;
  std::uint64_t nonFinitePoints = 0;
  std::uint64_t firstNonFinitePoint = 0;
  std::vector<ArrayProblem> arrays;     ///< Only arrays with non-finite values.

  bool clean() const;
  /// One line per kind of problem, each naming the count and the first index.
  std::vector<std::string> lines() const;
};

/// Checks every cell and value; parallel, deterministic.
ValidationReport validateMesh(const HexMesh& mesh);

/// Smallest of the eight corner Jacobian determinants of a cell, scaled by 1/h³ (h = longest edge),
/// so 1 for a unit cube corner and independent of the cell's size.
double minScaledCornerJacobian(const HexMesh& mesh, CellId cell);
/// minScaledCornerJacobian of cells first, first + 1, ... into `out` (one per element), bitwise the
/// same values: four cells at a time in AVX2 where the CPU has it (validateMesh's form).
void minScaledCornerJacobians(const HexMesh& mesh, CellId first, std::span<double> out);

/// Applies the policy: for Error throws InputError("<source>: validation: <first problem> ...")
/// unless the report is clean; for Warn returns the warning lines (empty when clean).
std::vector<std::string> enforceValidation(const ValidationReport& report, ValidationPolicy policy,
                                           const std::string& source);

}  // namespace vrf::mesh
