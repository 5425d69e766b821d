#pragma once
/// \file The order a fork-join construct guarantees, stated to ThreadSanitizer.
///
/// TSan sees only instrumented code, and Debian's libtbb and libembree3 are not: a task handed
/// to a worker inside those libraries carries no happens-before edge TSan can see, so it would
/// report races that cannot happen between the caller and the work it forked (for example a
/// parallel_for body reading what the caller wrote just before the loop, or an Embree build
/// callback reading the BVH's settings). ForkJoinOrdering states exactly the guarantee such a
/// construct gives and no more: everything the caller did before fork() happens before every
/// task's taskStarts(); every task's taskEnds() happens before the caller's join(). Tasks never
/// synchronise with one another through it, so a race between two tasks is still reported.
/// Outside a TSan build every call is empty.

#if defined(__SANITIZE_THREAD__)
#define VRF_THREAD_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define VRF_THREAD_SANITIZER 1
#endif
#endif

#ifdef VRF_THREAD_SANITIZER
extern "C" void __tsan_acquire(void* address);
extern "C" void __tsan_release(void* address);
#endif

namespace vrf {

class ForkJoinOrdering {
 public:
  void fork() { release(&forked_); }
  void taskStarts() { acquire(&forked_); }
  void taskEnds() { release(&joined_); }
  void join() { acquire(&joined_); }

 private:
#ifdef VRF_THREAD_SANITIZER
  static void acquire(char* token) { __tsan_acquire(token); }
  static void release(char* token) { __tsan_release(token); }
#else
  static void acquire(char*) {}
  static void release(char*) {}
#endif
  char forked_ = 0;  // only the addresses matter: TSan keys its clocks by them
  char joined_ = 0;
};

}  // namespace vrf
