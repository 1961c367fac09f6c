#include "monolss/core/run_paths.h"

#include <unistd.h>

#include <filesystem>

#include "monolss/core/error.h"
#include "monolss/core/text_fields.h"

namespace monolss {
namespace {

namespace fs = std::filesystem;

// Whether `inner` is `outer` or lies below it.
bool Within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin(), o = outer.begin();
  for (; o != outer.end(); ++o, ++i) {
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

// Throws when the output cannot be written: wrong kind, or no writable directory to create it in.
void CheckWritable(const std::string& what, const std::string& path, bool is_dir) {
  std::error_code error;
  const fs::path p = fs::absolute(path).lexically_normal();
  const bool exists = fs::exists(p, error);
  if (!exists && fs::is_symlink(p, error)) {
    throw Error(what + " " + path + " is a symlink to " + fs::read_symlink(p, error).string() +
                ", which does not exist; remove the link or give another path");
  }
  if (const std::string name = p.filename().string(); HasControlCharacter(name)) {
    throw Error(what + ": the name " + EscapedName(name) + " holds a control character; give another");
  }
  if (exists && is_dir && !fs::is_directory(p, error)) {
    throw Error(what + " " + path + " is a file; give a directory");
  }
  if (exists && !is_dir && fs::is_directory(p, error)) {
    throw Error(what + " " + path + " is a directory; give a file name");
  }
  if (!is_dir && !path.empty() && path.back() == '/') {
    throw Error(what + " " + path + " ends in '/'; give a file name");
  }
  fs::path ancestor = p.parent_path();  // outputs are created (or staged) beside their target
  while (!ancestor.empty() && !fs::exists(ancestor, error)) ancestor = ancestor.parent_path();
  if (ancestor.empty()) ancestor = ".";
  if (!fs::is_directory(ancestor, error)) {
    throw Error(what + " " + path + ": " + ancestor.string() + " is a file, not a directory");
  }
  if (::access(ancestor.c_str(), W_OK | X_OK) != 0) {
    throw Error(what + " " + path + ": cannot write in " + ancestor.string() + " (permission denied)");
  }
}

}  // namespace

std::string ResolvedPath(const std::string& path) {
  std::error_code error;
  fs::path p = fs::weakly_canonical(fs::absolute(path), error);
  if (error) p = fs::absolute(path).lexically_normal();
  std::string text = p.string();
  while (text.size() > 1 && text.back() == '/') text.pop_back();
  return text;
}

RunPaths& RunPaths::Input(const std::string& what, const std::string& path) {
  if (!path.empty()) inputs_.push_back({what, path});
  return *this;
}

RunPaths& RunPaths::OutputFile(const std::string& what, const std::string& path) {
  if (!path.empty()) outputs_.push_back({what, path, false});
  return *this;
}

RunPaths& RunPaths::OutputDir(const std::string& what, const std::string& path) {
  if (!path.empty()) outputs_.push_back({what, path, true});
  return *this;
}

void RunPaths::Check() const {
  for (const Entry& out : outputs_) {
    const fs::path o = ResolvedPath(out.path);
    for (const Entry& in : inputs_) {
      const fs::path i = ResolvedPath(in.path);
      const char* relation = o == i ? "is" : Within(o, i) ? "lies inside" : Within(i, o) ? "contains" : nullptr;
      if (!relation) continue;
      throw Error(out.what + " " + out.path + " " + relation + " the input " + in.what + " " + in.path +
                  ": an output never overwrites what the run reads; choose another path");
    }
  }
  for (size_t a = 0; a < outputs_.size(); ++a) {
    for (size_t b = a + 1; b < outputs_.size(); ++b) {
      const fs::path pa = ResolvedPath(outputs_[a].path), pb = ResolvedPath(outputs_[b].path);
      if (Within(pa, pb) || Within(pb, pa)) {
        throw Error(outputs_[a].what + " " + outputs_[a].path + " and " + outputs_[b].what + " " +
                    outputs_[b].path + " overlap; give each output its own place");
      }
    }
  }
  for (const Entry& out : outputs_) CheckWritable(out.what, out.path, out.is_dir);
}

}  // namespace monolss
