#include "vrf/field/kinematics.h"

#include <algorithm>

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/field/gradient.h"

namespace vrf::field {
namespace {

constexpr std::size_t kGrain = 1u << 14;

mesh::DataArray makeArray(std::string_view name, int components, std::size_t tuples) {
  mesh::DataArray a;
  a.name = std::string(name);
  a.components = components;
  a.values.assign(tuples * static_cast<std::size_t>(components), 0.0f);
  return a;
}

/// Fills `array` tuple by tuple: write(J, node, out) stores the tuple of node `node` at out.
template <typename Write>
void fillFromGradient(const mesh::DataArray& gradient, mesh::DataArray& array, Write write) {
  const std::size_t nodes = gradient.tuples();
  const auto stride = static_cast<std::size_t>(array.components);
  parallelForChunks(nodes, kGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t n = begin; n < end; ++n) write(gradientAt(gradient, n), n, array.values.data() + n * stride);
  });
}

}  // namespace

DerivedSelection parseDerivedSelection(std::string_view list, std::string_view source) {
  DerivedSelection s;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string_view item = list.substr(start, comma - start);
    if (item == "strain") {
      s.strainRate = true;
    } else if (item == "strain6") {
      s.strainRate = s.strainRateSymmetric6 = true;
    } else if (item == "vorticity") {
      s.vorticity = true;
    } else if (item == "q") {
      s.qCriterion = true;
    } else if (item == "speed") {
      s.speed = true;
    } else if (!item.empty()) {
      throwInputError(source, "--derived",
                      "unknown quantity '" + std::string(item) + "' (expected strain, strain6, vorticity, q, speed)");
    }
    start = comma + 1;
  }
  return s;
}

std::vector<mesh::DataArray> deriveKinematics(const mesh::DataArray& gradient, const mesh::DataArray* velocity,
                                              const DerivedSelection& selection) {
  if (gradient.components != 9) throw InternalError("deriveKinematics: gradient array must have 9 components");
  const std::size_t nodes = gradient.tuples();
  std::vector<mesh::DataArray> out;
  if (selection.strainRate) {
    mesh::DataArray d = makeArray(kStrainRateName, selection.strainRateSymmetric6 ? 6 : 9, nodes);
    if (selection.strainRateSymmetric6) {
      fillFromGradient(gradient, d, [](const Mat3d& j, std::size_t, float* o) {
        const Mat3d s = strainRate(j);
        const double v[6] = {s(0, 0), s(1, 1), s(2, 2), s(0, 1), s(1, 2), s(0, 2)};
        for (int k = 0; k < 6; ++k) o[k] = static_cast<float>(v[k]);
      });
    } else {
      fillFromGradient(gradient, d, [](const Mat3d& j, std::size_t, float* o) {
        const Mat3d s = strainRate(j);
        for (Eigen::Index r = 0; r < 3; ++r)
          for (Eigen::Index c = 0; c < 3; ++c) o[r * 3 + c] = static_cast<float>(s(r, c));
      });
    }
    out.push_back(std::move(d));
  }
  if (selection.vorticity) {
    mesh::DataArray w = makeArray(kVorticityName, 3, nodes);
    fillFromGradient(gradient, w, [](const Mat3d& j, std::size_t, float* o) {
      const Vec3d v = vorticity(j);
      for (Eigen::Index k = 0; k < 3; ++k) o[k] = static_cast<float>(v[k]);
    });
    out.push_back(std::move(w));
  }
  if (selection.qCriterion) {
    mesh::DataArray q = makeArray(kQCriterionName, 1, nodes);
    fillFromGradient(gradient, q, [](const Mat3d& j, std::size_t, float* o) { o[0] = static_cast<float>(qCriterion(j)); });
    out.push_back(std::move(q));
  }
  if (selection.speed) {
    if (!velocity || velocity->components != 3 || velocity->tuples() != nodes)
      throw InternalError("deriveKinematics: speed needs a 3-component velocity with one tuple per node");
    mesh::DataArray s = makeArray(kSpeedName, 1, nodes);
    fillFromGradient(gradient, s, [velocity](const Mat3d&, std::size_t n, float* o) {
      o[0] = static_cast<float>(vectorAt(*velocity, n).norm());
    });
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace vrf::field
