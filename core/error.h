// Errors caused by bad user input: a malformed file, a missing path, an invalid option.
// They carry enough context (file, line, field, offending text) to be fixed without a debugger;
// the CLI prints the message and exits with kInputErrorExitCode.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace monolss {

inline constexpr int kInputErrorExitCode = 2;

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Where in a text input something was found; line is 1-based, 0 when unknown.
struct TextLocation {
  std::string file;
  int line = 0;
};

// Throws Error("FILE:LINE: field NAME: 'TEXT' PROBLEM").
[[noreturn]] void ThrowFieldError(const TextLocation& where, std::string_view field,
                                  std::string_view text, std::string_view problem);

// Throws Error("FILE:LINE: PROBLEM").
[[noreturn]] void ThrowLineError(const TextLocation& where, std::string_view problem);

}  // namespace monolss
