#include "monolss/core/zip_writer.h"

#include <zip.h>

#include <cstdio>
#include <ctime>
#include <filesystem>

#include "monolss/core/atomic_file.h"
#include "monolss/core/error.h"
#include "monolss/core/interrupt_cleanup.h"

namespace monolss {
namespace {

constexpr time_t kEntryTime = 1577836800;  // 2020-01-01 00:00:00 UTC

}  // namespace

void WriteZipAtomically(const std::string& path, const std::vector<ZipEntry>& entries) {
  const std::string temporary = TemporarySibling(path);
  RegisterTemporaryPath(temporary);  // libzip creates it when it closes the archive
  int error = 0;
  zip_t* archive = zip_open(temporary.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  if (!archive) {
    UnregisterTemporaryPath(temporary);
    throw Error(path + ": cannot create the archive");
  }
  const auto fail = [&](const std::string& what) {
    zip_discard(archive);
    std::remove(temporary.c_str());
    UnregisterTemporaryPath(temporary);
    throw Error(path + ": " + what);
  };
  for (const ZipEntry& e : entries) {
    zip_source_t* src = zip_source_buffer(archive, e.bytes.data(), e.bytes.size(), 0);
    const zip_int64_t index = src ? zip_file_add(archive, e.name.c_str(), src, ZIP_FL_OVERWRITE) : -1;
    if (index < 0) {
      if (src) zip_source_free(src);
      fail("cannot add " + e.name);
    }
    zip_set_file_compression(archive, index, e.deflate ? ZIP_CM_DEFLATE : ZIP_CM_STORE,
                             e.deflate ? 9 : 0);
    zip_file_set_mtime(archive, index, kEntryTime, 0);
    zip_file_set_external_attributes(archive, index, 0, ZIP_OPSYS_UNIX, 0100644u << 16);
  }
  if (zip_close(archive) != 0) fail("cannot write the archive");  // the buffers live until here
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) std::remove(temporary.c_str());
  UnregisterTemporaryPath(temporary);
  if (ec) {
    throw Error(path + ": cannot rename the finished archive into place (" + ec.message() + ")");
  }
}

}  // namespace monolss
