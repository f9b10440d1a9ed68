#include "metricsfm/temp_files.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <mutex>

namespace metricsfm {
namespace {

// Fixed slots the signal handler can read without allocating: a path per slot, 0-terminated.
constexpr int kSlots = 16;
constexpr std::size_t kPathMax = 4096;
char g_paths[kSlots][kPathMax];
std::atomic<bool> g_used[kSlots];
std::mutex g_mutex;

int Register(const std::filesystem::path& p) {
  const std::string s = std::filesystem::absolute(p).string();
  if (s.size() >= kPathMax) return -1;
  std::lock_guard<std::mutex> lock(g_mutex);
  for (int i = 0; i < kSlots; ++i)
    if (!g_used[i].load()) {
      std::memcpy(g_paths[i], s.c_str(), s.size() + 1);
      g_used[i].store(true);
      return i;
    }
  return -1;
}

void Unregister(int slot) {
  if (slot >= 0) g_used[slot].store(false);
}

void OnSignal(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (g_used[i].load()) ::unlink(g_paths[i]);  // async-signal-safe; a folder stays for the next start
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

}  // namespace

TempFiles::TempFiles(std::vector<std::filesystem::path> paths) : paths_(std::move(paths)) {
  for (const auto& p : paths_) slots_.push_back(Register(p));
}

TempFiles::~TempFiles() {
  for (int s : slots_) Unregister(s);
  if (committed_) return;
  std::error_code ec;
  for (const auto& p : paths_) std::filesystem::remove_all(p, ec);
}

void TempFiles::Commit() { committed_ = true; }

void InstallInterruptCleanup() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace metricsfm
