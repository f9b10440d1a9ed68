#include "metricsfm/pipeline/workspace_lease.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <sys/stat.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#include "metricsfm/error.hpp"
#include "metricsfm/version.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

// A workspace from before the marker: its report.json is ours ({"stages": {...}, "warnings": [...]})
// beside one of our folders (what `scale --model`/`--cloud` wrote), or every entry of WS/state is a
// stage record.
bool IsOlderWorkspace(const fs::path& root) {
  std::error_code ec;
  std::ifstream report(root / "report.json");
  const std::string text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  const bool our_report = text.find("\"stages\"") != std::string::npos && text.find("\"warnings\"") != std::string::npos;
  bool our_folder = false;
  for (const char* f : {"aligned", "metric", "sparse", "dense"}) our_folder = our_folder || fs::is_directory(root / f, ec);
  if (our_report && our_folder) return true;
  if (!fs::is_directory(root / "state", ec)) return false;
  bool any = false;
  for (const auto& e : fs::directory_iterator(root / "state", ec)) {
    if (e.path().extension() != ".json") return false;
    std::ifstream in(e.path());
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find("\"fingerprint\"") == std::string::npos) return false;
    any = true;
  }
  return any;
}

void ClaimFolder(const fs::path& root) {
  std::error_code ec;
  const fs::path marker = root / WorkspaceLease::kMarker;
  if (fs::exists(marker, ec)) return;
  if (fs::exists(root, ec) && !fs::is_directory(root, ec)) ThrowBadInput(root.string(), "", "is a file, not a workspace folder");
  const bool fresh = !fs::exists(root, ec) || fs::is_empty(root, ec);
  if (!fresh && !IsOlderWorkspace(root))
    ThrowBadInput(root.string(), "",
                  "an existing folder that is not a metricsfm workspace (no " + std::string(WorkspaceLease::kMarker) +
                      "); metricsfm writes only into a new or empty folder or one it made, so give another --workspace");
  fs::create_directories(root, ec);
  if (ec) ThrowBadInput(root.string(), "", "cannot create the workspace folder: " + ec.message());
  std::ofstream out(marker);
  out << "metricsfm " << kVersion << " workspace\n";
  if (!out) ThrowBadInput(marker.string(), "", "cannot be written");
}

// A batch task holds the lock and starts `metricsfm run` in the workspace: the child receives the
// locked descriptor and its number in kLockFdEnv. It adopts the lock only when that descriptor is
// open on this very WS/.lock and the lock on it is ours (flock on the shared open file succeeds).
bool AdoptInheritedLock(const fs::path& lock) {
  const char* env = std::getenv(WorkspaceLease::kLockFdEnv);
  if (!env || !*env) return false;
  char* end = nullptr;
  const long fd = std::strtol(env, &end, 10);
  if (*end || fd < 0 || fd > 1 << 20) return false;
  struct stat inherited {}, file {};
  if (::fstat(static_cast<int>(fd), &inherited) != 0 || ::stat(lock.c_str(), &file) != 0) return false;
  if (inherited.st_dev != file.st_dev || inherited.st_ino != file.st_ino) return false;
  return ::flock(static_cast<int>(fd), LOCK_EX | LOCK_NB) == 0;
}

}  // namespace

WorkspaceLease::WorkspaceLease(const fs::path& root) {
  ClaimFolder(root);
  const fs::path lock = root / kLock;
  if (AdoptInheritedLock(lock)) return;  // the parent's lock covers this process; it releases it
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) ThrowBadInput(lock.string(), "", std::string("cannot be opened: ") + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw Error(ErrorKind::kBusy, root.string() + ": another metricsfm command is writing this workspace (" +
                                        lock.string() + " is locked); wait for it to end, or use another --workspace");
    ThrowBadInput(lock.string(), "", std::string("cannot be locked: ") + std::strerror(err));
  }
}

int WorkspaceLease::InheritableFd() const {
  if (fd_ < 0) return -1;
  const int flags = ::fcntl(fd_, F_GETFD);
  if (flags >= 0) ::fcntl(fd_, F_SETFD, flags & ~FD_CLOEXEC);
  return fd_;
}

bool WorkspaceLease::Held(const fs::path& root) {
  const int fd = ::open((root / kLock).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return held;
}

WorkspaceLease::~WorkspaceLease() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace metricsfm
