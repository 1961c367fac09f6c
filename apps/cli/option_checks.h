// Checks of numeric options with messages a user can act on ("--epochs: must be 1 or more, got
// -1"), for CLI11's ->check(); CLI11's own print their range to 300 digits.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace monolss::apps {

// `lowest` <= value <= `highest`; `strict_lowest` makes the lower bound exclusive.
inline CLI::Validator InRange(double lowest, double highest, bool strict_lowest = false) {
  const auto show = [](double v) { return CLI::detail::to_string(v); };
  std::string rule = strict_lowest ? "must be more than " + show(lowest) : "must be " + show(lowest) + " or more";
  if (highest < 1e300) rule += " and at most " + show(highest);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value)) return "'" + text + "' is not a number";
        const bool low_ok = strict_lowest ? value > lowest : value >= lowest;
        return low_ok && value <= highest ? std::string() : rule + ", got " + text;
      },
      // Shown in --help after the type, e.g. "FLOAT in [0, 1]".
      highest < 1e300 ? "in " + std::string(strict_lowest ? "(" : "[") + show(lowest) + ", " + show(highest) + "]"
                      : std::string(strict_lowest ? "> " : ">= ") + show(lowest));
}

// A path given as "" would mean "not given" (or the current directory) by accident.
inline CLI::Validator NotEmpty() {
  return CLI::Validator([](std::string& text) { return text.empty() ? std::string("must not be empty") : std::string(); },
                        "");
}

inline CLI::Validator AtLeast(double lowest) { return InRange(lowest, 1e308); }
inline CLI::Validator Positive() { return InRange(0, 1e308, true); }

}  // namespace monolss::apps
