#pragma once
/// \file Analytic velocity fields with exact gradients (docs/model.md §4): the
/// built-in datasets, and the ground truth that gradient and orientation tests compare against.
/// Each flow also names the domain it is meant to be meshed on (gen/mesh_shapes.h).

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vrf/core/types.h"

namespace vrf::gen {

/// The kind of mesh a flow lives on.
enum class DomainShape {
  Box,             ///< Axis-aligned box [lower, upper].
  Annulus,         ///< Cylinders innerRadius <= r <= outerRadius, 0 <= z <= height, full circle.
  SphericalShell,  ///< innerRadius <= R <= outerRadius (cubed-sphere shell).
  Ball,            ///< R <= outerRadius (cubed-sphere ball: inner cube + 6 transition patches).
};

/// A flow's natural domain and the default resolution (cells per logical axis) of its mesh.
struct FlowDomain {
  DomainShape shape = DomainShape::Box;
  Vec3d lower{-1.0, -1.0, -1.0};  ///< Box only.
  Vec3d upper{1.0, 1.0, 1.0};     ///< Box only.
  double innerRadius = 0.0;       ///< Annulus, SphericalShell.
  double outerRadius = 1.0;       ///< Annulus, SphericalShell, Ball.
  double height = 1.0;            ///< Annulus only.
  /// Box: nx, ny, nz. Annulus: nr, ntheta, nz. Shell: n, n (cells per cube-face edge), nR.
  /// Ball: n, n (inner cube cells per edge), nR (layers from the cube to the sphere).
  std::array<int, 3> resolution{16, 16, 16};
};

/// A steady velocity field u(x) with its exact gradient J_ij = du_i/dx_j (row = component).
class Flow {
 public:
  virtual ~Flow() = default;
  /// Velocity at x (Cartesian).
  virtual Vec3d velocity(const Vec3d& x) const = 0;
  /// Exact gradient J_ij = du_i/dx_j at x.
  virtual Mat3d gradient(const Vec3d& x) const = 0;
  /// The domain this flow is meant to be meshed on.
  virtual FlowDomain domain() const = 0;
  /// True when tr J = 0 everywhere (false only for a linear flow with a non-traceless J0).
  virtual bool incompressible() const { return true; }
};

/// Flow parameters by name (e.g. "R1", "eps", "J0"); values are text, parsed by the flow.
using FlowParameters = std::map<std::string, std::string>;

/// One accepted parameter of a flow, for help texts and error messages.
struct FlowParameterInfo {
  std::string name;
  std::string defaultValue;  ///< As shown to users ("0.875", "pi/d", "0.1*Omega1*R1").
  std::string meaning;
};

/// What a flow is, where it lives and which parameters it takes.
struct FlowInfo {
  std::string name;
  std::string summary;
  std::string domain;  ///< The mesh it is generated on, in words.
  std::vector<FlowParameterInfo> parameters;
};

/// Every flow makeFlow knows, in documentation order.
const std::vector<FlowInfo>& flowCatalog();

/// Alias accepted by makeFlow for "wavy-vortex" (the built-in Taylor–Couette scene).
inline constexpr const char* kTaylorCouetteAlias = "taylor-couette";

/// Creates a flow by name: "couette", "taylor-vortex", "wavy-vortex", "abc", "burgers", "hill",
/// "stokes-sphere", "linear", "toy-cases" (or kTaylorCouetteAlias). Throws InputError for an unknown name or parameter
/// (listing the accepted ones) and for a value that is not a number or out of range.
std::unique_ptr<Flow> makeFlow(const std::string& name, const FlowParameters& parameters = {});

/// Names accepted by makeFlow, in documentation order.
std::vector<std::string> flowNames();

}  // namespace vrf::gen
