// yaml-cpp keeps both copies of a key given twice in a mapping and answers with the first, which
// silently ignores the user's second value. Every YAML file the project reads is refused instead.
#pragma once

#include <string>

namespace monolss {

// Throws Error naming `source`, the line and the key of the first key that a mapping (at any
// depth) repeats. Text that is not YAML is left to the caller's parser.
void CheckYamlKeysUnique(const std::string& text, const std::string& source);

}  // namespace monolss
