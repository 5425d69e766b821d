#include "support/exr_attribute.h"

#include "vrf/image/exr.h"

namespace vrf::test {

std::string exrAttribute(const std::filesystem::path& exr, const std::string& name) {
  image::ExrAttributes attributes;
  image::readExr(exr, &attributes);
  const auto found = attributes.find(name);
  return found == attributes.end() ? "<none>" : found->second;
}

}  // namespace vrf::test
