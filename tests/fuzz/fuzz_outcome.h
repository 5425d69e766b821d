#pragma once
// What a fuzz target may see: a result, or an InputError (the expected rejection). Everything
// else escapes to libFuzzer, which reports it as a crash: InternalError is the project's own bug
// signal, and any other exception, a crash or a sanitizer report is a bug too.
#include <cstdint>

#include "vrf/core/error.h"

namespace vrf::fuzz {

/// Memory budget the readers get under the fuzzer: far below libFuzzer's 2 GB RSS limit, so a
/// size bomb must be an InputError from the budget, not an out-of-memory report.
inline constexpr std::uint64_t kFuzzMemoryBudget = std::uint64_t{256} << 20;

template <class F>
void expectResultOrInputError(F&& f) {
  try {
    f();
  } catch (const InputError&) {
    // Rejected input: the expected outcome for most mutations.
  }
}

}  // namespace vrf::fuzz
