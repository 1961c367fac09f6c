// Internal: runs the enclosed work with a given OpenMP thread count on the calling thread only,
// restoring the thread's previous count on exit. OpenMP keeps the count per thread, so other
// threads (and other Detectors) keep theirs; nothing process-wide changes.
#pragma once

#include <omp.h>

namespace monolss::detect {

class ThreadScope {
 public:
  explicit ThreadScope(int num_threads) : previous_(omp_get_max_threads()) {
    if (num_threads > 0) omp_set_num_threads(num_threads);
  }
  ~ThreadScope() { omp_set_num_threads(previous_); }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int previous_;
};

}  // namespace monolss::detect
