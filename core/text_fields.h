// Splitting text into lines and whitespace-separated fields, and strict number parsing,
// shared by the KITTI label, calibration and split readers.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "monolss/core/error.h"

namespace monolss {

// Splits on '\n'; strips a trailing '\r' from each line (CRLF files) and a UTF-8 byte-order mark
// at the start of the text. A final line without a newline is kept; the empty string after a
// final newline is not.
std::vector<std::string_view> SplitLines(std::string_view text);

// Splits on spaces and tabs (any run of them); leading/trailing blanks are ignored.
std::vector<std::string_view> SplitFields(std::string_view line);

// True when the line holds only blanks.
bool IsBlank(std::string_view line);

// Parses a finite double (decimal or scientific notation, optional leading '+');
// anything else, NaN and infinities included, throws a field error; so do numbers beyond a
// double's range, saying whether they overflow or underflow.
double ParseFiniteDouble(std::string_view text, const TextLocation& where, std::string_view field);

// Parses an integer-valued number ("0", "2", "1.0"); throws a field error otherwise.
int ParseIntegral(std::string_view text, const TextLocation& where, std::string_view field);

// The default bound of ReadTextFile: far above any real text input (the largest, a sidecar of a
// crowded frame or the image sizes of all of KITTI, are under 1 MB).
inline constexpr size_t kMaxTextFileBytes = size_t{64} << 20;

// Whether `text` holds a control character (a byte below 0x20, or 0x7f): a newline in a file name
// would break a list of names such as .monolss-set.
bool HasControlCharacter(std::string_view text);
// `text` in single quotes for a message, each control character written as \xNN.
std::string EscapedName(std::string_view text);

// Why `path` cannot be read as a file: "a directory, not a file" or "not a regular file (a FIFO,
// device or socket)"; empty for a regular file, or nothing at all (opening says that).
std::string SpecialFileProblem(const std::string& path);

// Reads a whole regular file of at most max_bytes. Throws Error naming the file when it cannot
// be read, is a directory, a FIFO, a device or a socket (which could block or never end), or is
// larger.
std::string ReadTextFile(const std::string& path, size_t max_bytes = kMaxTextFileBytes);

}  // namespace monolss
