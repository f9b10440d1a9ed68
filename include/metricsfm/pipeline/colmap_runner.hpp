// The one place that starts the `colmap` program. Every call is logged in the workspace with
// its full command line, so a user can rerun it by hand; a failure becomes an Error that names
// the step and shows COLMAP's last lines.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace metricsfm {

struct ColmapInfo {
  std::filesystem::path binary;
  std::string version;     // e.g. "3.8"
  std::string banner;      // first line of `colmap -h`
  bool has_cuda = false;
};

struct ColmapRunOptions {
  // Called with each line COLMAP prints (e.g. to drive a progress bar).
  std::function<void(const std::string& line)> on_line;
  bool echo = false;       // also copy COLMAP's output to stderr (--verbose)
  int tail_lines = 20;     // lines of COLMAP's output quoted in an error
};

class ColmapRunner {
 public:
  // Finds the binary: `explicit_binary` when given, then $METRICSFM_COLMAP, then PATH. Throws
  // kExternalTool with what to do when none is found or it does not run.
  explicit ColmapRunner(std::filesystem::path log_dir, const std::string& explicit_binary = "");

  static std::filesystem::path Locate(const std::string& explicit_binary);
  const ColmapInfo& info() const { return info_; }
  const std::filesystem::path& log_dir() const { return log_dir_; }

  // Runs `colmap <command> <args...>` with QT_QPA_PLATFORM=offscreen and writes everything it
  // prints to <log_dir>/<step>.log. Throws kExternalTool on a non-zero exit and kInterrupted
  // when the user pressed Ctrl-C (the child is stopped first).
  void Run(const std::string& step, const std::string& command,
           const std::vector<std::string>& args, const ColmapRunOptions& options = {}) const;

  // The command line as a shell would need it typed (for logs and messages).
  std::string CommandLine(const std::string& command, const std::vector<std::string>& args) const;

 private:
  std::filesystem::path log_dir_;
  ColmapInfo info_;
};

// `s` as a POSIX shell needs it typed: as is when it holds only safe characters, else single-quoted.
std::string ShellQuote(const std::string& s);

// Runs a program, returning its exit status; output goes line by line to `on_line` and the
// file `log`. Exposed for tests of the process handling. Throws kInterrupted on Ctrl-C.
int RunProcess(const std::vector<std::string>& argv, const std::filesystem::path& log,
               const std::function<void(const std::string&)>& on_line,
               const std::vector<std::string>& extra_env = {});

// Parses the first lines of `colmap -h` ("COLMAP 3.8 -- ...", "(Commit ... with CUDA)").
ColmapInfo ParseColmapBanner(const std::string& help_text);

}  // namespace metricsfm
