#include "support/error_capture.h"

#include "vrf/core/error.h"

namespace vrf::test {

std::string inputErrorOf(const std::function<void()>& body) {
  try {
    body();
  } catch (const InputError& error) {
    return error.what();
  }
  return std::string(kNoInputError);
}

}  // namespace vrf::test
