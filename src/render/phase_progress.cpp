#include "vrf/render/phase_progress.h"

#include <unistd.h>

#include <cstdio>
#include <exception>

namespace vrf::render {

PhaseProgress::PhaseProgress(bool enabled, std::string label)
    : enabled_(enabled && ::isatty(2) != 0), label_(std::move(label)), uncaught_(std::uncaught_exceptions()) {
  if (!enabled_) return;
  draw(false);
  ticker_ = std::thread([this] {
    std::unique_lock lock(mutex_);
    while (!wake_.wait_for(lock, std::chrono::milliseconds(250), [this] { return stopping_; })) {
      lock.unlock();
      draw(false);
      lock.lock();
    }
  });
}

PhaseProgress::~PhaseProgress() {
  if (!enabled_) return;
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  ticker_.join();
  if (std::uncaught_exceptions() > uncaught_) {
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
  } else {
    draw(true);
  }
}

void PhaseProgress::update(double fraction) {
  if (!enabled_) return;
  const int percent = static_cast<int>(fraction * 100.0);
  if (percent_.exchange(percent) != percent) draw(false);
}

void PhaseProgress::draw(bool final) {
  static std::mutex printing;  // one line at a time, whichever thread draws
  const std::lock_guard lock(printing);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const int percent = percent_.load();
  if (final) {
    std::fprintf(stderr, "\r\033[Kvrf: %s %.2f s\n", label_.c_str(), elapsed);
  } else if (percent >= 0) {
    const double fraction = percent / 100.0;
    const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    std::fprintf(stderr, "\r\033[Kvrf: %s %3d%%  elapsed %.1f s  ETA %.1f s", label_.c_str(), percent, elapsed, eta);
  } else {
    std::fprintf(stderr, "\r\033[Kvrf: %s ... %.1f s", label_.c_str(), elapsed);
  }
  std::fflush(stderr);
}

}  // namespace vrf::render
