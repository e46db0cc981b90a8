#include "sdpa_threads.h"

#include <pthread.h>

#include <atomic>
#include <cstdint>

#include <sdpa_newton.h>

extern "C" {
int __real_pthread_create(pthread_t* thread, const pthread_attr_t* attr, void* (*start)(void*),
                          void* arg);
int __real_pthread_join(pthread_t thread, void** result);
int __wrap_pthread_create(pthread_t* thread, const pthread_attr_t* attr, void* (*start)(void*),
                          void* arg);
int __wrap_pthread_join(pthread_t thread, void** result);
int __real_pthread_mutex_lock(pthread_mutex_t* mutex);
int __real_pthread_mutex_unlock(pthread_mutex_t* mutex);
int __wrap_pthread_mutex_lock(pthread_mutex_t* mutex);
int __wrap_pthread_mutex_unlock(pthread_mutex_t* mutex);
}

namespace {

thread_local int t_inline_depth = 0;
// The result of the last inline "thread" on this thread, for its join. SDPA joins each thread
// before it starts the next batch, and its thread functions return nullptr.
thread_local void* t_last_result = nullptr;
std::atomic<long> g_inlined{0};

// glibc's pthread_t is the address of the thread's descriptor, a user-space pointer: values
// with the top bit set are never real threads.
constexpr std::uintptr_t kInlineMark = std::uintptr_t{1} << (sizeof(std::uintptr_t) * 8 - 1);

bool IsSchurComplementThread(void* (*start)(void*)) {
  return start == &sdpa::Newton::compute_bMat_sparse_SDP_thread_func ||
         start == &sdpa::Newton::compute_bMat_dense_SDP_thread_func;
}

}  // namespace

extern "C" int __wrap_pthread_create(pthread_t* thread, const pthread_attr_t* attr,
                                     void* (*start)(void*), void* arg) {
  if (t_inline_depth > 0 && IsSchurComplementThread(start)) {
    const long n = g_inlined.fetch_add(1, std::memory_order_relaxed);
    t_last_result = start(arg);
    *thread = static_cast<pthread_t>(kInlineMark | static_cast<std::uintptr_t>(n));
    return 0;
  }
  return __real_pthread_create(thread, attr, start, arg);
}

extern "C" int __wrap_pthread_join(pthread_t thread, void** result) {
  if ((static_cast<std::uintptr_t>(thread) & kInlineMark) != 0) {
    if (result != nullptr) *result = t_last_result;
    return 0;
  }
  return __real_pthread_join(thread, result);
}

// SDPA hands out the Schur complement's (i, j) jobs under one static mutex, a lock and an
// unlock per job (a tenth of the solve in perf). While its one thread runs in the caller,
// nobody else takes jobs: the lock has nothing to guard.
extern "C" int __wrap_pthread_mutex_lock(pthread_mutex_t* mutex) {
  if (t_inline_depth > 0 && mutex == &sdpa::Newton::job_mutex) return 0;
  return __real_pthread_mutex_lock(mutex);
}

extern "C" int __wrap_pthread_mutex_unlock(pthread_mutex_t* mutex) {
  if (t_inline_depth > 0 && mutex == &sdpa::Newton::job_mutex) return 0;
  return __real_pthread_mutex_unlock(mutex);
}

namespace riderless::gains::internal {

InlineSdpaThreads::InlineSdpaThreads() { ++t_inline_depth; }
InlineSdpaThreads::~InlineSdpaThreads() { --t_inline_depth; }
long InlineSdpaThreads::inlined() { return g_inlined.load(std::memory_order_relaxed); }

}  // namespace riderless::gains::internal
