#include "metricsfm/io/atomic_file.hpp"

#include <unistd.h>

#include <sstream>

#include "metricsfm/error.hpp"

namespace fs = std::filesystem;

namespace metricsfm {

void WriteFileAtomically(const fs::path& path, const std::function<void(std::ofstream&)>& write,
                         bool binary) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  fs::path tmp = path;
  tmp += ".tmp-" + std::to_string(::getpid());
  try {
    {
      std::ofstream out(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
      if (!out) throw Error(ErrorKind::kBadInput, tmp.string() + ": cannot open for writing");
      write(out);
      out.flush();
      if (!out) throw Error(ErrorKind::kInternal, tmp.string() + ": write failed (disk full?)");
    }
    fs::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

std::string ReadFileToString(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowBadInput(path.string(), "", "cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace metricsfm
