#include "monolss/core/yaml_keys.h"

#include <set>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "monolss/core/error.h"

namespace monolss {

void CheckYamlKeysUnique(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return;
  }
  std::vector<YAML::Node> pending = {root};  // no recursion: nesting depth cannot exhaust the stack
  while (!pending.empty()) {
    const YAML::Node node = pending.back();
    pending.pop_back();
    std::set<std::string> keys;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (node.IsMap()) {
        const YAML::Node key = it->first;
        if (key.IsScalar() && !keys.insert(key.Scalar()).second) {
          ThrowFieldError({source, key.Mark().line + 1}, "key", key.Scalar(), "is given twice");
        }
        pending.push_back(it->second);
      } else {
        pending.push_back(*it);
      }
    }
  }
}

}  // namespace monolss
