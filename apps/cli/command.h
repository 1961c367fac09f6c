// The subcommands of the `monolss` tool. Each file apps/<name>_command.cc adds its options to a
// CLI11 subcommand and returns the function that runs it; main.cc holds the table.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace monolss::apps {

// Runs the command after parsing; returns the process exit code.
using CommandRunner = std::function<int()>;

CommandRunner SetupEvalCommand(CLI::App* command);
CommandRunner SetupDemoCommand(CLI::App* command);
CommandRunner SetupSynthCommand(CLI::App* command);
CommandRunner SetupRefineCommand(CLI::App* command);
CommandRunner SetupRefineEvalCommand(CLI::App* command);
CommandRunner SetupCheckSubmissionCommand(CLI::App* command);
CommandRunner SetupDetectCommand(CLI::App* command);
CommandRunner SetupSubmitCommand(CLI::App* command);

// Gives the memory freed while a detector loaded its checkpoint back to the system: main()
// keeps freed memory for reuse (fresh pages are slow here), which would otherwise carry the
// checkpoint's ~90 MB, scattered under the network's weights, through the whole run.
void ReleaseLoadingMemory();

// SIGINT, SIGTERM and SIGHUP end the process after removing the run's temporary outputs
// (staging directories, files not yet in place), so that a stopped run leaves earlier results
// exactly as they were and nothing half-written. Call first in main(), before any thread starts.
void StartInterruptWatcher();

// `monolss train ARGS` replaces this process with `monolss-train ARGS` (found beside this
// executable); returns only by throwing monolss::Error when that program is missing.
int RunTrainProgram(int argc, char** argv);

}  // namespace monolss::apps
