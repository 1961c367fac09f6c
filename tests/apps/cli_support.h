// Running the `monolss` binary from tests.
#pragma once

#include <string>

namespace monolss::testing {

struct RunResult {
  int exit_code;
  std::string output;  // stdout and stderr
};

// Runs `monolss ARGS` through the shell and collects its output and exit code.
RunResult RunMonolss(const std::string& args);
// Runs a shell command line the same way.
RunResult RunCommand(const std::string& command_line);

}  // namespace monolss::testing
