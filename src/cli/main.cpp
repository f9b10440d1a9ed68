// metricsfm: photos or video of a room to a metric 3D model. This file parses the command line
// and maps errors to the exit codes documented in docs/cli.md.
#include <cstdio>
#include <exception>
#include <string>

#include "commands.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/temp_files.hpp"
#include "metricsfm/version.hpp"

int main(int argc, char** argv) {
  using namespace metricsfm;
  InstallInterruptCleanup();
  CLI::App app{"metricsfm: metric 3D models of indoor spaces from photos or video, scaled by furniture heights"};
  app.set_version_flag("--version", std::string("metricsfm ") + kVersion);
  app.require_subcommand(1);
  app.fallthrough();  // global options may follow the subcommand: "metricsfm run --workspace WS"
  cli::GlobalOptions global;
  app.add_option("--workspace,-w", global.workspace, "Workspace folder (created if missing)");
  app.add_option("--threads,-j", global.threads, "Worker threads (0 = all cores, at most 256)");
  app.add_flag("--verbose,-v", global.verbose, "Print external tools' output and more detail");
  app.add_flag("--quiet,-q", global.quiet, "No progress output")->each([](const std::string&) { Progress::SetEnabled(false); });
  app.add_option("--colmap", global.colmap, "Path to the colmap binary (default: $METRICSFM_COLMAP, then PATH)");

  cli::AddRun(app, global);
  cli::AddReconstruct(app, global);
  cli::AddAlign(app, global);
  cli::AddScale(app, global);
  cli::AddEvaluate(app, global);
  cli::AddSynth(app, global);
  cli::AddConvert(app, global);
  cli::AddInfo(app, global);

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
  } catch (const std::exception& e) {
    std::fprintf(stderr, "metricsfm: internal error: %s\n", e.what());
    return ExitCode(ErrorKind::kInternal);
  }
  return 0;
}
