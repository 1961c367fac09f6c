// How a monolss program turns a parsed command into an exit code: bad user input
// (monolss::Error) is one clear message and exit code 2, any other exception an internal error
// (exit 1). Shared by `monolss` and `monolss-train`.
#pragma once

#include <cstdio>
#include <exception>
#include <functional>

#include <CLI/CLI.hpp>

#include "core/error.h"

namespace monolss::apps {

// Parses the command line into `app`; a parse error (or --help) gives its exit code.
inline bool ParseCommandLine(CLI::App& app, int argc, char** argv, int* exit_code) {
  try {
    app.parse(argc, argv);
    return true;
  } catch (const CLI::ParseError& e) {
    *exit_code = app.exit(e) == 0 ? 0 : kInputErrorExitCode;
    return false;
  }
}

inline int RunReportingErrors(const std::function<int()>& run) {
  try {
    return run();
  } catch (const Error& e) {
    std::fprintf(stderr, "monolss: error: %s\n", e.what());
    return kInputErrorExitCode;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "monolss: internal error: %s\n", e.what());
    return 1;
  }
}

}  // namespace monolss::apps
