// What a file is, by its name's extension (case-insensitive): the images the programs read
// (core/image_io.h: PNG, JPEG) and the videos they write (apps/video_io.h).
#pragma once

#include <string>

namespace monolss::apps {

// ".png" for "a/B.PNG"; "" without an extension.
std::string LowercaseExtension(const std::string& path);

bool IsImageFileName(const std::string& path);  // .png, .jpg, .jpeg
bool IsVideoFileName(const std::string& path);  // .avi, .mp4, .mkv

}  // namespace monolss::apps
