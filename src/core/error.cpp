#include "vrf/core/error.h"

namespace vrf {

std::string formatInputError(std::string_view source, std::string_view place, std::string_view what) {
  std::string message(source);
  if (!place.empty()) {
    message += ": ";
    message += place;
  }
  message += ": ";
  message += what;
  // One line, always: a newline inside a message would break scripts that grep logs.
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';
  return message;
}

void throwInputError(std::string_view source, std::string_view place, std::string_view what) {
  throw InputError(formatInputError(source, place, what));
}

}  // namespace vrf
