// `monolss train ...` runs the training program `monolss-train ...`, which sits beside this
// executable: training is the one task that needs LibTorch, and keeping it in its own program
// keeps LibTorch's start-up (~0.6 s, ~165 MB) out of every other command.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/cli/process.h"
#include "monolss/core/error.h"

namespace monolss::apps {

std::string TrainProgramPath() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) throw Error("train: cannot locate this executable to find monolss-train beside it");
  return (self.parent_path() / "monolss-train").string();
}

int RunTrainProgram(int argc, char** argv) {
  const std::string program = TrainProgramPath();
  if (access(program.c_str(), X_OK) != 0) {
    throw Error("train: " + program +
                " is missing: this build has no training (configure with -DMONOLSS_WITH_TORCH=ON, "
                "which needs LibTorch)");
  }
  std::vector<char*> args = {const_cast<char*>(program.c_str())};
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  execv(program.c_str(), args.data());
  throw Error("train: cannot run " + program + ": " + std::strerror(errno));
}

}  // namespace monolss::apps
