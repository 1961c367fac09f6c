// A progress line on stderr for long runs: done/total, items per second and ETA. Redrawn in
// place on a terminal; otherwise printed every 10%.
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
  int total_, done_ = 0, last_decile_ = -1, last_printed_ = -1;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace monolss
