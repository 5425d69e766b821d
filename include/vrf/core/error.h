#pragma once
/// \file Error types. Every failure that reaches the user is one of these; `main()` maps them to
/// exit codes (InputError -> 1, anything else -> 2).

#include <stdexcept>
#include <string>
#include <string_view>

namespace vrf {

/// Base of all vrf errors.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input or usage: a malformed file, a wrong option, an invalid mesh. Exit code 1.
/// The message is one line: "<file>: <place>: <what is wrong>".
class InputError : public Error {
 public:
  using Error::Error;
};

/// A bug or an environment failure inside vrf (out of memory, a library error). Exit code 2.
class InternalError : public Error {
 public:
  using Error::Error;
};

/// Formats the one-line message "<source>: <place>: <what>" (place may be empty).
std::string formatInputError(std::string_view source, std::string_view place, std::string_view what);

/// Throws InputError with formatInputError(source, place, what).
[[noreturn]] void throwInputError(std::string_view source, std::string_view place,
                                  std::string_view what);

}  // namespace vrf
