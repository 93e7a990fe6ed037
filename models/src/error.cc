#include "fg/models/error.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace fg {

std::string UnreadableFileReason(const std::string& path) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) return "it does not exist";
  if (std::filesystem::is_directory(status)) return "it is a directory";
  if (!std::filesystem::is_regular_file(status)) return "it is not a regular file (a FIFO, socket or device)";
  if (!std::ifstream(path, std::ios::binary).good()) return "it cannot be opened";
  return "";
}

}  // namespace fg

namespace fg::internal {

void DemandFailed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "fluentgrasp: internal error: FG_DEMAND(%s) failed at %s:%d\n", condition,
               file, line);
  std::abort();
}

}  // namespace fg::internal
