#include "metricsfm/peak_memory.hpp"

#include <algorithm>
#include <atomic>
#include <fstream>
#include <string>

namespace metricsfm {
namespace {

std::atomic<long> g_child_peak_kb{0};

// VmHWM of /proc/self/status, KiB (0 where there is no /proc).
long OwnPeakKb() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return 0;
}

}  // namespace

bool ResetPeakMemory() {
  g_child_peak_kb = 0;
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";  // 5: reset the peak resident set size to the current one
  clear.flush();
  return static_cast<bool>(clear);
}

double PeakMemoryMb() { return static_cast<double>(std::max(OwnPeakKb(), g_child_peak_kb.load())) / 1024.0; }

void NoteChildPeakKb(long max_rss_kb) {
  long seen = g_child_peak_kb.load();
  while (max_rss_kb > seen && !g_child_peak_kb.compare_exchange_weak(seen, max_rss_kb)) {
  }
}

}  // namespace metricsfm
