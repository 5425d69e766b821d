#pragma once
/// \file Removal of a run's temporary files when SIGINT or SIGTERM ends it. The handler may only
/// make async-signal-safe calls, so the temporaries live in a fixed-size registry of plain
/// character arrays that the handler walks with unlink(), before _exit(128 + signal). SIGKILL runs
/// no handler: AtomicOutputFile names its temporaries after the PID and sweeps those of dead
/// processes instead (atomic_file.h).

#include <filesystem>

namespace vrf {

/// Installs the SIGINT/SIGTERM handlers (idempotent). Called once by the `vrf` executable; a
/// library user that installs its own handlers may call removeRegisteredTemporaries() from them.
void installSignalCleanup();

/// Registers `path` for removal on a signal; returns the slot to pass to unregisterTemporary, or
/// -1 when the registry is full (the path is then only covered by the stale-temporary sweep).
int registerTemporary(const std::filesystem::path& path);

/// Forgets a slot (after the temporary was renamed into place or removed). -1 is ignored.
void unregisterTemporary(int slot);

/// Unlinks every registered temporary; async-signal-safe.
void removeRegisteredTemporaries() noexcept;

/// How many temporaries are registered now (tests).
int registeredTemporaryCount();

}  // namespace vrf
