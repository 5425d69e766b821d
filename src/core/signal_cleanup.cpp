#include "vrf/core/signal_cleanup.h"

#include <unistd.h>

#include <array>
#include <atomic>
#include <csignal>
#include <cstring>
#include <limits.h>

namespace vrf {
namespace {

/// One registry entry. `state` is Free, Writing (a thread is copying the path in) or Ready;
/// the handler only reads Ready slots, so it never sees half a path.
struct TemporarySlot {
  enum State : int { Free = 0, Writing = 1, Ready = 2 };
  std::atomic<int> state{Free};
  char path[PATH_MAX] = {};
};

// Enough for every output a run holds open at once (a frame's EXR and PNG, the timings, the
// pieces of a .pvtu being written, a spool); a run past this still sweeps stale files later.
constexpr std::size_t kSlots = 256;
std::array<TemporarySlot, kSlots> slots;
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free slot states");

std::atomic<bool> installed{false};

extern "C" void onTerminatingSignal(int signal) {
  removeRegisteredTemporaries();
  ::_exit(128 + signal);
}

}  // namespace

void installSignalCleanup() {
  if (installed.exchange(true)) return;
  struct sigaction action {};
  action.sa_handler = onTerminatingSignal;
  sigemptyset(&action.sa_mask);
  // Block the other signal while one runs, so the handler is not re-entered half way.
  sigaddset(&action.sa_mask, SIGINT);
  sigaddset(&action.sa_mask, SIGTERM);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

int registerTemporary(const std::filesystem::path& path) {
  const std::string& text = path.native();
  if (text.size() >= PATH_MAX) return -1;
  for (std::size_t i = 0; i < kSlots; ++i) {
    int expected = TemporarySlot::Free;
    if (!slots[i].state.compare_exchange_strong(expected, TemporarySlot::Writing)) continue;
    std::memcpy(slots[i].path, text.c_str(), text.size() + 1);
    slots[i].state.store(TemporarySlot::Ready);
    return static_cast<int>(i);
  }
  return -1;
}

void unregisterTemporary(int slot) {
  if (slot < 0 || static_cast<std::size_t>(slot) >= kSlots) return;
  slots[static_cast<std::size_t>(slot)].state.store(TemporarySlot::Free);
}

void removeRegisteredTemporaries() noexcept {
  for (TemporarySlot& slot : slots)
    if (slot.state.load() == TemporarySlot::Ready) ::unlink(slot.path);
}

int registeredTemporaryCount() {
  int count = 0;
  for (const TemporarySlot& slot : slots) count += slot.state.load() == TemporarySlot::Ready ? 1 : 0;
  return count;
}

}  // namespace vrf
