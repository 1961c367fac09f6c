// Split files (ImageSets/*.txt): one frame id per line, e.g. "000123"; the last line may lack a
// newline; blank lines are ignored. Ids are kept as written (KITTI uses 6 digits).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace monolss {

std::vector<std::string> ParseSplit(std::string_view text, const std::string& source);
std::vector<std::string> ReadSplitFile(const std::string& path);

// KITTI's spelling of frame number n: six digits, zero-padded ("000042").
std::string FormatFrameId(long number);

}  // namespace monolss
