// The metricsfm program: the command line parsed into the library's options, and errors mapped to
// the exit codes documented in docs/cli.md.
#include "metricsfm/cli.hpp"

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "commands.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/temp_files.hpp"
#include "metricsfm/version.hpp"

namespace metricsfm::cli {

namespace {

constexpr const char* kDescription = "metricsfm: metric 3D models of indoor spaces from photos or video, scaled by furniture heights";

void BuildApp(CLI::App& app, GlobalOptions& global) {
  app.set_version_flag("--version", std::string("metricsfm ") + kVersion);
  app.require_subcommand(1);
  app.fallthrough();  // global options may follow the subcommand: "metricsfm run --workspace WS"
  app.add_option("--workspace,-w", global.workspace, "Workspace folder (created if missing)");
  app.add_option("--threads,-j", global.threads, "Worker threads (0 = all cores, at most 256)");
  app.add_flag("--verbose,-v", global.verbose, "Print external tools' output and more detail");
  app.add_flag("--quiet,-q", global.quiet, "No progress output")->each([](const std::string&) { Progress::SetEnabled(false); });
  app.add_option("--colmap", global.colmap, "Path to the colmap binary (default: $METRICSFM_COLMAP, then PATH)");

  AddRun(app, global);
  AddReconstruct(app, global);
  AddAlign(app, global);
  AddScale(app, global);
  AddMeasure(app, global);
  AddMesh(app, global);
  AddEvaluate(app, global);
  AddSynth(app, global);
  AddConvert(app, global);
  AddInfo(app, global);
  AddBatch(app, global);
}

void AddFlags(const CLI::App& app, const std::string& command, std::vector<FlagInfo>& out) {
  for (const CLI::Option* o : app.get_options()) {
    FlagInfo f;
    f.command = command;
    for (const auto& n : o->get_lnames()) f.names.push_back("--" + n);
    for (const auto& n : o->get_snames()) f.names.push_back("-" + n);
    if (f.names.empty()) continue;  // positional
    f.takes_value = o->get_type_size() != 0;
    f.value_type = o->get_type_name();
    out.push_back(f);
  }
}

}  // namespace

std::string CheckRunFlags(const std::vector<std::string>& options) {
  CLI::App app{kDescription};
  GlobalOptions global;
  BuildApp(app, global);
  app.get_subcommand("run")->callback(std::function<void()>());  // parse only: nothing runs
  std::vector<std::string> args{"run", "--images", ".", "--workspace", "."};
  args.insert(args.end(), options.begin(), options.end());
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes the arguments last first
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

std::vector<FlagInfo> ListFlags() {
  CLI::App app{kDescription};
  GlobalOptions global;
  BuildApp(app, global);
  std::vector<FlagInfo> flags;
  AddFlags(app, "", flags);
  for (const CLI::App* sub : app.get_subcommands({})) AddFlags(*sub, sub->get_name(), flags);
  return flags;
}

int Main(int argc, char** argv) {
  InstallInterruptCleanup();
  CLI::App app{kDescription};
  GlobalOptions global;
  BuildApp(app, global);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "metricsfm: %s (see metricsfm --help)\n", e.what());
    return ExitCode(ErrorKind::kUsage);
  } catch (const Error& e) {
    const std::string kind = ErrorKindName(e.kind()), message = e.what();
    if (message.rfind(kind + ":", 0) == 0)  // the message already names its class
      std::fprintf(stderr, "metricsfm: %s\n", message.c_str());
    else
      std::fprintf(stderr, "metricsfm: %s: %s\n", kind.c_str(), message.c_str());
    return ExitCode(e.kind());
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the system refuses (too long, no permission, a file where a folder must be): named
    // with the system's reason, as bad input.
    const std::string path = !e.path1().empty() ? e.path1().string() : e.path2().string();
    std::fprintf(stderr, "metricsfm: bad input: %s: %s\n", path.c_str(), e.code().message().c_str());
    return ExitCode(ErrorKind::kBadInput);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "metricsfm: internal error: %s\n", e.what());
    return ExitCode(ErrorKind::kInternal);
  }
  return 0;
}

}  // namespace metricsfm::cli
