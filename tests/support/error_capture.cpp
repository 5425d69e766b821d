#include "support/error_capture.h"

#include <gtest/gtest.h>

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

std::string oneLineInputErrorOf(const std::function<void()>& body) {
  const std::string message = inputErrorOf(body);
  if (message == kNoInputError) {
    ADD_FAILURE() << "expected an InputError";
    return "";
  }
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  return message;
}

}  // namespace vrf::test
