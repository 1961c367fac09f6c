#include "tests/apps/cli_support.h"

#include <sys/wait.h>

#include <cstdio>

namespace monolss::testing {

RunResult RunMonolss(const std::string& args) { return RunCommand(std::string(MONOLSS_BINARY) + " " + args); }

RunResult RunCommand(const std::string& command_line) {
  const std::string command = command_line + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  RunResult result{-1, ""};
  if (!pipe) return result;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) result.output.append(buffer, n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace monolss::testing
