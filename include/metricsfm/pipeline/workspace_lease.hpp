// What a command that writes a workspace holds for its whole run: the workspace marker (a folder
// becomes a workspace only when metricsfm creates it, finds it empty, or finds its marker, so a
// user's own folder is never written into) and an advisory lock on WS/.lock (a second writer is
// refused at once; the kernel releases the lock when the process ends, however it ends).
#pragma once

#include <filesystem>

namespace metricsfm {

class WorkspaceLease {
 public:
  // Creates `root` (and its marker) when missing or empty; refuses (kBadInput, exit 3) an
  // existing non-empty folder without the marker, naming it; then takes the lock, refusing
  // (kBusy, exit 8) when another process holds it. Workspaces made before the marker existed are
  // recognised (their report.json beside aligned/, metric/, sparse/ or dense/, or their WS/state/
  // stage records) and given one.
  explicit WorkspaceLease(const std::filesystem::path& root);
  ~WorkspaceLease();
  WorkspaceLease(const WorkspaceLease&) = delete;
  WorkspaceLease& operator=(const WorkspaceLease&) = delete;

  // The lock's descriptor, made to survive exec, for a child that works in the same workspace
  // under this lease (it finds the number in kLockFdEnv and adopts the lock instead of being
  // refused); -1 when this lease adopted its parent's.
  int InheritableFd() const;
  // True when some process holds `root`'s lock now (a shared probe, released at once).
  static bool Held(const std::filesystem::path& root);

  static constexpr const char* kMarker = ".metricsfm-workspace";
  static constexpr const char* kLock = ".lock";
  static constexpr const char* kLockFdEnv = "METRICSFM_WORKSPACE_LOCK_FD";

 private:
  int fd_ = -1;
};

}  // namespace metricsfm
