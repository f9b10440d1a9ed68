// Peak resident memory, per stage: the largest resident set of this process or of any program it
// ran (COLMAP) since the last ResetPeakMemory. The workspace records it with each stage in
// report.json ("peak_memory_mb") and starts the next stage's window.
#pragma once

namespace metricsfm {

// Starts a new window: this process's high-water mark is reset (Linux: /proc/self/clear_refs),
// and the programs' peaks are forgotten. False when the kernel would not reset it (the window
// then reaches back to the process's start for this process's own memory).
bool ResetPeakMemory();

// MiB: max(this process's high-water mark, the largest program's peak) in the current window.
double PeakMemoryMb();

// A finished program's peak resident set (wait4's ru_maxrss, KiB), for the window.
void NoteChildPeakKb(long max_rss_kb);

}  // namespace metricsfm
