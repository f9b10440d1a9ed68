// A one-node Slurm cluster for the batch tests: munged, slurmctld and slurmd (Debian's munge and
// slurm-wlm) started on 127.0.0.1 with their own key, config, state and logs in a temporary
// folder, and stopped (with every job) when the object goes.
#pragma once

#include <filesystem>
#include <string>
#include <sys/types.h>

namespace metricsfm::test {

class LocalSlurm {
 public:
  // Starts the daemons under `dir` and waits until the node is idle; false with `why` set when a
  // program is missing or a daemon does not come up (its log's last lines in `why`).
  bool Start(const std::filesystem::path& dir, std::string& why);
  ~LocalSlurm();

  // The SLURM_CONF every client (sbatch, squeue, scontrol) must see; Start sets it in this
  // process's environment, so children inherit it.
  const std::filesystem::path& conf() const { return conf_; }
  // `scontrol show job JOB` condensed to one line per array task: "1_0 COMPLETED 0:0".
  std::string JobStates(const std::string& job) const;
  // True once no task of `job` is pending or running (polls up to `timeout_s`).
  bool WaitForJob(const std::string& job, double timeout_s) const;

 private:
  std::filesystem::path dir_, conf_;
  pid_t munged_ = -1, slurmctld_ = -1, slurmd_ = -1;
};

}  // namespace metricsfm::test
