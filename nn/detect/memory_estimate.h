// What the detector's buffers need for an input size, checked before anything is allocated, so
// that an input size the machine cannot hold is refused at once and precisely rather than by
// running out of memory later.
#pragma once

#include <cstdint>
#include <string>

namespace monolss::detect {

// About how many bytes a detector for a width x height network input holds: its weights and
// the dense graph's buffers, which grow with the input's pixels, and the RoI stage's at 50 RoIs.
// Measured with `/usr/bin/time -v monolss detect --threshold 0 --input-size` (peak RSS 413 MB at
// 1280x384, 767 MB at 2560x768, 1420 MB at 3840x1152: at most 266 bytes per input pixel over
// 270 MiB). The weights grow a little too: with more tiles fewer Winograd layers keep their 3x3
// kernels instead of transformed weights.
int64_t EstimatedDetectorBytes(int width, int height);

// How many more bytes this process may have: the machine's available memory (MemAvailable), and
// under a `ulimit -v` (RLIMIT_AS) what it leaves beyond the process's current size. Read, never
// changed.
int64_t AvailableProcessBytes();

// Empty when the estimate fits what is available; otherwise a sentence with both numbers.
std::string InputMemoryProblem(int width, int height);

}  // namespace monolss::detect
