#include "core/run_paths.h"

#include <filesystem>

#include "core/error.h"

namespace monolss {
namespace {

namespace fs = std::filesystem;

// The absolute path with symlinks of its existing part resolved.
fs::path Resolved(const std::string& path) {
  std::error_code error;
  fs::path p = fs::weakly_canonical(fs::absolute(path), error);
  if (error) p = fs::absolute(path).lexically_normal();
  std::string text = p.string();
  while (text.size() > 1 && text.back() == '/') text.pop_back();
  return text;
}

// Whether `inner` is `outer` or lies below it.
bool Within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin(), o = outer.begin();
  for (; o != outer.end(); ++o, ++i) {
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

}  // namespace

RunPaths& RunPaths::Input(const std::string& what, const std::string& path) {
  if (!path.empty()) inputs_.push_back({what, path});
  return *this;
}

RunPaths& RunPaths::Output(const std::string& what, const std::string& path) {
  if (!path.empty()) outputs_.push_back({what, path});
  return *this;
}

void RunPaths::Check() const {
  for (const Entry& out : outputs_) {
    const fs::path o = Resolved(out.path);
    for (const Entry& in : inputs_) {
      const fs::path i = Resolved(in.path);
      const char* relation = o == i ? "is" : Within(o, i) ? "lies inside" : Within(i, o) ? "contains" : nullptr;
      if (!relation) continue;
      throw Error(out.what + " " + out.path + " " + relation + " the input " + in.what + " " + in.path +
                  ": an output never overwrites what the run reads; choose another path");
    }
  }
}

}  // namespace monolss
