// One exception type for the whole pipeline. The category decides the exit code of the
// metricsfm command (docs/cli.md), the message is what the user reads: it names the file or
// step and what went wrong, on one line.
#pragma once

#include <stdexcept>
#include <string>

namespace metricsfm {

enum class ErrorKind {
  kInternal = 1,             // a bug or an unexpected system failure
  kUsage = 2,                // bad command line
  kBadInput = 3,             // an input file or folder is missing, corrupt or inconsistent
  kReconstructionFailed = 4, // SfM or MVS could not produce a model from the input
  kScaleUndetermined = 5,    // the evidence cannot fix the metric scale
  kExternalTool = 7,         // a required program (colmap) is missing or failed
  kBusy = 8,                 // another metricsfm command is writing the same workspace
  kScenesFailed = 9,         // batch: one or more scenes failed (each workspace says why)
  kInterrupted = 130,        // Ctrl-C (128 + SIGINT, as shells report it)
};

// Exit code the metricsfm command returns for an error of this kind.
constexpr int ExitCode(ErrorKind kind) { return static_cast<int>(kind); }
const char* ErrorKindName(ErrorKind kind);

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

// Shorthand for the most common case: a file that cannot be read as what it claims to be.
// `where` is a byte offset, a line number or an element index, spelled by the caller.
[[noreturn]] void ThrowBadInput(const std::string& file, const std::string& where,
                                const std::string& problem);

}  // namespace metricsfm
