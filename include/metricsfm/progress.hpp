// Progress for long stages: "stage n/total elapsed ETA". On a terminal it redraws one bar
// line; into a pipe or log it writes plain lines, at most one per `plain_interval` seconds,
// so logs stay readable. Every stage reports through this one class.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <mutex>
#include <string>

namespace metricsfm {

class Progress {
 public:
  // total == 0 means unknown: only the count and elapsed time are shown.
  Progress(std::string stage, std::size_t total, std::FILE* out = stderr);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Advance(std::size_t n = 1);  // thread-safe
  void Set(std::size_t done);       // thread-safe
  void Finish();                    // prints the final line once

  // Text of the status line for `done` of `total` after `elapsed_s` seconds (for tests).
  static std::string Format(const std::string& stage, std::size_t done, std::size_t total,
                            double elapsed_s, bool bar);

  // Globally silence progress (--quiet, tests).
  static void SetEnabled(bool enabled);

 private:
  void Print(bool final_line);

  std::string stage_;
  std::size_t total_;
  std::size_t done_ = 0;
  std::FILE* out_;
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
  std::mutex mutex_;
};

}  // namespace metricsfm
