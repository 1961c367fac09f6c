#include "monolss/nn/detect/memory_estimate.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>

namespace monolss::detect {
namespace {

constexpr int64_t kFixedBytes = int64_t{270} << 20;
constexpr int64_t kBytesPerInputPixel = 266;

std::string Gigabytes(int64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f GB", static_cast<double>(bytes) / (int64_t{1} << 30));
  return text;
}

// The kernel's estimate of the memory that can be had without swapping (MemAvailable), else all
// of the machine's.
int64_t AvailableMachineBytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  int64_t kilobytes = 0;
  while (meminfo >> key >> kilobytes) {
    if (key == "MemAvailable:") return kilobytes * 1024;
    meminfo.ignore(256, '\n');
  }
  return int64_t{::sysconf(_SC_PHYS_PAGES)} * ::sysconf(_SC_PAGESIZE);
}

}  // namespace

int64_t EstimatedDetectorBytes(int width, int height) {
  return kFixedBytes + kBytesPerInputPixel * int64_t{width} * height;
}

int64_t AvailableProcessBytes() {
  const int64_t page = ::sysconf(_SC_PAGESIZE);
  int64_t available = AvailableMachineBytes();
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    int64_t size_pages = 0;  // the first field of statm: the process's virtual size in pages
    std::ifstream("/proc/self/statm") >> size_pages;
    available = std::min(available, static_cast<int64_t>(limit.rlim_cur) - size_pages * page);
  }
  return std::max<int64_t>(available, 0);
}

std::string InputMemoryProblem(int width, int height) {
  const int64_t needed = EstimatedDetectorBytes(width, height), available = AvailableProcessBytes();
  if (needed <= available) return "";
  return "a " + std::to_string(width) + " x " + std::to_string(height) + " network input needs about " +
         Gigabytes(needed) + ", more than the " + Gigabytes(available) +
         " this process can have (the machine's available memory, or what its ulimit -v leaves)";
}

}  // namespace monolss::detect
