// The metricsfm command line as a library: the program's main() and the CLI fuzzer
// (bench/fuzz/fuzz_cli.cpp) call the same parser, and the fuzzer draws from the real flags.
#pragma once

#include <string>
#include <vector>

namespace metricsfm::cli {

// Parses argv and runs the command; returns the exit code (docs/cli.md), after printing one line
// "metricsfm: <what>" for an error.
int Main(int argc, char** argv);

struct FlagInfo {
  std::string command;             // "" for the global flags, else the subcommand ("run", "synth", ...)
  std::vector<std::string> names;  // "--threads", "-j"
  bool takes_value = false;
  std::string value_type;          // CLI11's type name ("INT", "FLOAT", "TEXT", ...)
};
// Every flag of every subcommand, as --help shows them.
std::vector<FlagInfo> ListFlags();

}  // namespace metricsfm::cli
