#include "metricsfm/progress.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>

namespace metricsfm {
namespace {

std::atomic<bool> g_enabled{true};
constexpr double kPlainInterval = 5.0;  // seconds between plain log lines
constexpr double kTtyInterval = 0.1;    // seconds between bar redraws

std::string Clock(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%02ld:%02ld", s / 60, s % 60);
  return buf;
}

}  // namespace

Progress::Progress(std::string stage, std::size_t total, std::FILE* out)
    : stage_(std::move(stage)),
      total_(total),
      out_(out),
      tty_(out != nullptr && isatty(fileno(out))),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

Progress::~Progress() { Finish(); }

void Progress::SetEnabled(bool enabled) { g_enabled = enabled; }

std::string Progress::Format(const std::string& stage, std::size_t done, std::size_t total,
                             double elapsed_s, bool bar) {
  std::string line = stage + " ";
  if (total > 0) {
    const double frac = std::min(1.0, static_cast<double>(done) / static_cast<double>(total));
    if (bar) {
      constexpr int kWidth = 24;
      const int filled = static_cast<int>(frac * kWidth);
      line += "[" + std::string(filled, '#') + std::string(kWidth - filled, '.') + "] ";
    }
    line += std::to_string(done) + "/" + std::to_string(total);
    char pct[16];
    std::snprintf(pct, sizeof pct, " (%3.0f%%)", frac * 100.0);
    line += pct;
    const double eta = done > 0 ? elapsed_s * (static_cast<double>(total - std::min(done, total)) /
                                              static_cast<double>(done))
                                : NAN;
    line += " elapsed " + Clock(elapsed_s) + " ETA " + Clock(eta);
  } else {
    line += std::to_string(done) + " elapsed " + Clock(elapsed_s);
  }
  return line;
}

void Progress::Advance(std::size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += n;
  Print(false);
}

void Progress::Set(std::size_t done) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ = done;
  Print(false);
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  Print(true);
}

void Progress::Print(bool final_line) {
  if (!g_enabled || out_ == nullptr) return;
  const auto now = std::chrono::steady_clock::now();
  const double since_last = std::chrono::duration<double>(now - last_print_).count();
  if (!final_line && since_last < (tty_ ? kTtyInterval : kPlainInterval)) return;
  if (!final_line && !tty_ && total_ > 0 && done_ >= total_) return;  // the final line says it, once
  last_print_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::string line = Format(stage_, done_, total_, elapsed, tty_);
  if (tty_)
    std::fprintf(out_, "\r\033[K%s%s", line.c_str(), final_line ? "\n" : "");
  else
    std::fprintf(out_, "%s\n", line.c_str());
  std::fflush(out_);
}

}  // namespace metricsfm
