#pragma once

// Private to gains/: SDPA 7.3.16 forms the Schur complement one block at a time and starts
// (and joins) fresh threads for every block in every iteration — even with one thread set,
// when that one thread does all the work while the caller waits. On the gridded LMIs that
// is ~80 thread starts per grid point and iteration (8,000 clone3 calls for N = 100 with the
// blocks packed, measured with strace), a third of the solve on a 2-core VM. While an
// InlineSdpaThreads lives on a thread, the thread SDPA starts there for its Schur complement
// runs in the caller instead: the same function on the same data, without the thread (and
// without the lock around each of its jobs, which then has no one to guard against).
//
// How: the executables link with -Wl,--wrap= of pthread_create, pthread_join,
// pthread_mutex_lock and pthread_mutex_unlock (set by
// riderless_gains_synth's CMake target), which routes the calls made by statically linked
// code — SDPA's — through sdpa_threads.cc. Only SDPA's own Schur-complement thread functions
// are run inline, and only SDPA's job mutex is skipped, only while the guard lives and SDPA
// is set to one thread; everything else (OpenBLAS's pool and locks, std::thread, other
// libraries) goes to the real functions.

namespace riderless::gains::internal {

class InlineSdpaThreads {
 public:
  InlineSdpaThreads();
  ~InlineSdpaThreads();
  InlineSdpaThreads(const InlineSdpaThreads&) = delete;
  InlineSdpaThreads& operator=(const InlineSdpaThreads&) = delete;

  /// SDPA threads run inline so far in this process: 0 after a solve means the link lacks
  /// the wrap (SDPA then starts its threads as usual; slower, same result).
  static long inlined();
};

}  // namespace riderless::gains::internal
