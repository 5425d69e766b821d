#pragma once
// Captures the message of the one-line InputError that bad input must raise, so a test can
// compare the whole line (`<file>: <place>: <what>`) instead of only expecting a throw.
#include <functional>
#include <string>
#include <string_view>

namespace vrf::test {

/// What inputErrorOf returns when the body finished without an InputError.
inline constexpr std::string_view kNoInputError = "(no InputError)";

/// Runs `body`; returns the what() of the InputError it throws, or kNoInputError. Any other
/// exception propagates, so a test that expects a clean error fails on a crash-like throw.
std::string inputErrorOf(const std::function<void()>& body);

/// As inputErrorOf, and also a test failure unless the message is exactly one line; without an
/// InputError, a test failure and "".
std::string oneLineInputErrorOf(const std::function<void()>& body);

}  // namespace vrf::test
