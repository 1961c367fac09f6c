// How a monolss program turns a parsed command into an exit code: bad user input
// (monolss::Error) and a file system refusal (permission, full disk, a file in the way) are one
// clear message and exit code 2; any other exception is an internal error (exit 1). Shared by `monolss` and `monolss-train`.
#pragma once

#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <new>
#include <string>

#include <CLI/CLI.hpp>

#include "monolss/core/error.h"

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
  } catch (const std::filesystem::filesystem_error& e) {
    std::string paths = e.path1().string();
    if (!e.path2().empty()) paths += " -> " + e.path2().string();
    std::fprintf(stderr, "monolss: error: %s: %s\n", paths.c_str(), e.code().message().c_str());
    return kInputErrorExitCode;
  } catch (const std::bad_alloc&) {  // an input too large for this machine: the user's to fix
    std::fprintf(stderr, "monolss: error: out of memory: the run needs more memory than it can get (check the "
                         "inputs' sizes: images, --input-size, --batch)\n");
    return kInputErrorExitCode;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "monolss: internal error: %s\n", e.what());
    return 1;
  }
}

}  // namespace monolss::apps
