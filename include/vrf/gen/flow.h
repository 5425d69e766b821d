#pragma once
/// \file Analytic velocity fields with exact gradients (../shared/docs/vrf-model.md §4): the
/// built-in datasets, and the ground truth that gradient and orientation tests compare against.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vrf/core/types.h"

namespace vrf::gen {

/// A steady velocity field u(x) with its exact gradient J_ij = du_i/dx_j (row = component).
class Flow {
 public:
  virtual ~Flow() = default;
  virtual Vec3d velocity(const Vec3d& x) const = 0;
  virtual Mat3d gradient(const Vec3d& x) const = 0;
};

/// Flow parameters by name (e.g. "R1", "eps", "J0"); values are text, parsed by the flow.
using FlowParameters = std::map<std::string, std::string>;

/// Creates a flow by name: "couette", "taylor-vortex", "wavy-vortex", "abc", "burgers", "hill",
/// "stokes-sphere", "linear", "toy-cases". Throws InputError for an unknown name or parameter.
std::unique_ptr<Flow> makeFlow(const std::string& name, const FlowParameters& parameters = {});

/// Names accepted by makeFlow, in documentation order.
std::vector<std::string> flowNames();

}  // namespace vrf::gen
