// A minimal parallel loop over indices with dynamic scheduling. The first exception thrown by a
// task is rethrown in the caller after all workers stop.
#pragma once

#include <functional>

namespace monolss {

// num_threads <= 0 means one per hardware thread.
int ResolveThreadCount(int num_threads);

void ParallelFor(int count, int num_threads, const std::function<void(int)>& task);

}  // namespace monolss
