// monolss check-submission: is this zip what the KITTI object server accepts?
#include <cstdio>
#include <memory>

#include "apps/cli/command.h"
#include "monolss/core/split.h"
#include "monolss/core/submission.h"
#include "monolss/core/text_fields.h"

namespace monolss::apps {
namespace {

struct CheckArgs {
  std::string archive, split;
};

int RunCheck(const CheckArgs& args) {
  // A FIFO or a device cannot be checked (reading it could block or never end): exit 2, not 1.
  if (const std::string problem = SpecialFileProblem(args.archive); !problem.empty()) {
    throw Error(args.archive + ": " + problem);
  }
  const std::vector<std::string> ids = args.split.empty() ? StandardTestIds() : ReadSplitFile(args.split);
  const std::vector<SubmissionProblem> problems = CheckSubmissionZip(args.archive, ids);
  for (const SubmissionProblem& p : problems) std::printf("%s\n", FormatProblem(p).c_str());
  if (!problems.empty()) {
    std::printf("%s: %zu problem(s); the server would not accept it as it is\n", args.archive.c_str(),
                problems.size());
    return 1;
  }
  std::printf("%s: OK, %zu result files at the root, every line valid\n", args.archive.c_str(), ids.size());
  return 0;
}

}  // namespace

CommandRunner SetupCheckSubmissionCommand(CLI::App* command) {
  auto args = std::make_shared<CheckArgs>();
  command->footer(
      "Checks a submission zip from any source: <id>.txt files at the archive's root, exactly the "
      "expected ids (default: the 7518 KITTI testing ids 000000-007517), no folders or other "
      "files, every line 16 valid fields. Prints each problem as FILE:LINE: message and exits 1 "
      "when there is any.");
  command->add_option("archive", args->archive, "The zip archive")->required()->check(CLI::ExistingFile);
  command->add_option("--split", args->split, "A file of the expected ids")->check(CLI::ExistingFile);
  return [args] { return RunCheck(*args); };
}

}  // namespace monolss::apps
