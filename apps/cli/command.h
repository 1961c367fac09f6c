// The subcommands of the `monolss` tool. Each file apps/cli/<name>_command.cc adds its options to a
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

}  // namespace monolss::apps
