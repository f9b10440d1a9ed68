// Temporary files of a stage that are removed on every way out: when the guard is destroyed
// (success after Commit, failure, an exception, kInterrupted from the colmap runner) and when
// SIGINT or SIGTERM ends the process (InstallInterruptCleanup, called once by main). Folders are
// removed on the way out too, but not from a signal handler: a killed run's temporary folders are
// cleared when the stage next starts.
#pragma once

#include <filesystem>
#include <vector>

namespace metricsfm {

class TempFiles {
 public:
  explicit TempFiles(std::vector<std::filesystem::path> paths);  // files or folders
  ~TempFiles();                                                   // removes them unless committed
  TempFiles(const TempFiles&) = delete;
  TempFiles& operator=(const TempFiles&) = delete;
  void Commit();  // they became results (renamed) or are gone: nothing to remove

 private:
  std::vector<std::filesystem::path> paths_;
  std::vector<int> slots_;
  bool committed_ = false;
};

// SIGINT and SIGTERM unlink the files of every live TempFiles, then end the process as the signal
// would (exit status 128 + signal).
void InstallInterruptCleanup();

}  // namespace metricsfm
