#pragma once
/// \file Progress of one phase of a run (load, face topology and BVH, gradient, render, write) on
/// stderr: one line per phase, redrawn in place while the phase runs (its elapsed time, and with
/// update() its percentage and ETA), then left as the phase's final line ("vrf: load 3.21 s").
/// Only on a terminal: when stderr is not a TTY, or the run is quiet, it prints nothing (the run's
/// one-line summary and the --timings JSON carry the times).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace vrf::render {

class PhaseProgress {
 public:
  /// Starts the phase's line when `enabled` and stderr is a terminal.
  PhaseProgress(bool enabled, std::string label);
  /// Ends the line: the final time when the phase completed, erased when an exception is
  /// unwinding (the error message then starts on a clean line).
  ~PhaseProgress();
  PhaseProgress(const PhaseProgress&) = delete;
  PhaseProgress& operator=(const PhaseProgress&) = delete;

  /// The fraction done (0..1); thread-safe, cheap when the percentage did not change.
  void update(double fraction);

  /// Whether this phase draws anything.
  bool active() const { return enabled_; }

 private:
  void draw(bool final);

  bool enabled_;
  std::string label_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::atomic<int> percent_{-1};  ///< -1 until update() is called: elapsed time only.
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread ticker_;  ///< Redraws the elapsed time a few times a second.
  int uncaught_ = 0;    ///< std::uncaught_exceptions() at construction.
};

}  // namespace vrf::render
