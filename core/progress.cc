#include "monolss/core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace monolss {

Progress::Progress(std::string label, int total)
    : label_(std::move(label)), total_(total), tty_(::isatty(2)), start_(std::chrono::steady_clock::now()) {}

void Progress::Advance(int n) {
  done_ += n;
  if (tty_) Print(false);
}

void Progress::Finish() {
  if (tty_) Print(true);
}

void Progress::Print(bool final_line) {
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = seconds > 0 ? done_ / seconds : 0;
  const double eta = rate > 0 ? (total_ - done_) / rate : 0;
  std::fprintf(stderr, "\r%s %d/%d  %.2f/s  ETA %.0f s%s", label_.c_str(), done_, total_, rate, eta,
               final_line ? "\n" : "   ");
  std::fflush(stderr);
}

}  // namespace monolss
