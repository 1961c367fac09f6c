// A progress line on stderr for long runs: done/total, items per second and ETA, redrawn in
// place. Only when stderr is a terminal: logs and pipes get no progress noise.
#pragma once

#include <chrono>
#include <string>

namespace monolss {

class Progress {
 public:
  Progress(std::string label, int total);
  void Advance(int n = 1);
  void Finish();

 private:
  void Print(bool final_line);
  std::string label_;
  int total_, done_ = 0;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace monolss
