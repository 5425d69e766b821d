#pragma once
/// \file Kinematic quantities derived from the velocity gradient J_ij = du_i/dx_j
/// (docs/model.md §0): rate of strain D = (J + J^T)/2, spin W = (J - J^T)/2, vorticity
/// omega = curl u (W v = omega x v / 2), Q-criterion Q = (|W|^2 - |D|^2)/2 (Frobenius norms;
/// > 0 where rotation dominates strain), speed |u|. Point functions are inline; the array functions produce the derived point arrays.

#include <string>
#include <string_view>
#include <vector>

#include "vrf/core/types.h"
#include "vrf/mesh/data_array.h"

namespace vrf::field {

/// Rate-of-strain tensor D = (J + J^T)/2.
inline Mat3d strainRate(const Mat3d& j) { return 0.5 * (j + j.transpose()); }

/// Spin tensor W = (J - J^T)/2.
inline Mat3d spin(const Mat3d& j) { return 0.5 * (j - j.transpose()); }

/// Vorticity omega = curl u = (dw/dy - dv/dz, du/dz - dw/dx, dv/dx - du/dy).
inline Vec3d vorticity(const Mat3d& j) {
  return Vec3d(j(2, 1) - j(1, 2), j(0, 2) - j(2, 0), j(1, 0) - j(0, 1));
}

/// Q-criterion (|W|_F^2 - |D|_F^2)/2; equals -tr(J^2)/2, the second invariant for traceless J.
inline double qCriterion(const Mat3d& j) {
  return 0.5 * (spin(j).squaredNorm() - strainRate(j).squaredNorm());
}

/// Which derived point arrays to produce.
struct DerivedSelection {
  bool strainRate = false;
  bool strainRateSymmetric6 = false;  ///< Store D as 6 components XX, YY, ZZ, XY, YZ, XZ (VTK order) instead of 9.
  bool vorticity = false;
  bool qCriterion = false;
  bool speed = false;
};

/// Array names of the derived quantities.
inline constexpr std::string_view kStrainRateName = "strain_rate";
inline constexpr std::string_view kVorticityName = "vorticity";
inline constexpr std::string_view kQCriterionName = "q_criterion";
inline constexpr std::string_view kSpeedName = "speed";

/// Parses a comma-separated list of "strain", "strain6", "vorticity", "q", "speed"; throws
/// InputError("<source>: --derived: unknown quantity 'x' ...") for anything else.
DerivedSelection parseDerivedSelection(std::string_view list, std::string_view source);

/// Derived point arrays from the nodal gradient (9 components, row-major) and, for speed, the
/// velocity (3 components; may be null when speed is not selected). Parallel, deterministic.
std::vector<mesh::DataArray> deriveKinematics(const mesh::DataArray& gradient, const mesh::DataArray* velocity,
                                              const DerivedSelection& selection);

}  // namespace vrf::field
