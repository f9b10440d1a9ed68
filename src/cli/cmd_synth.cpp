// synth: the synthetic furnished-room generator (issue #3).
#include "commands.hpp"
#include "metricsfm/error.hpp"

namespace metricsfm::cli {

void AddSynth(CLI::App& app, GlobalOptions&) {
  auto* cmd = app.add_subcommand("synth", "Generate a synthetic furnished room with exact ground truth");
  auto out = std::make_shared<std::string>();
  auto seed = std::make_shared<unsigned>(1);
  cmd->add_option("--out,-o", *out, "Output folder")->required();
  cmd->add_option("--seed", *seed, "Random seed (same seed, same bytes)")->capture_default_str();
  cmd->callback([] { StagesNotBuilt("synth", "synth (issue #3)"); });
}

}  // namespace metricsfm::cli
