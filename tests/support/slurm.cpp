#include "support/slurm.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "metricsfm/pipeline/colmap_runner.hpp"
#include "support/test_util.hpp"

namespace fs = std::filesystem;

namespace metricsfm::test {
namespace {

std::string Capture(const std::vector<std::string>& argv) {
  std::string out;
  try {
    RunProcess(argv, {}, [&](const std::string& l) { out += l + "\n"; });
  } catch (const std::exception& e) {
    out += e.what();
  }
  return out;
}

std::string Tail(const fs::path& file, int lines) {
  std::ifstream in(file);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string t;
  for (std::size_t i = all.size() > static_cast<std::size_t>(lines) ? all.size() - lines : 0; i < all.size(); ++i) t += all[i] + "\n";
  return t;
}

std::string Which(const std::string& program) {
  for (const char* dir : {"/usr/sbin", "/usr/bin", "/sbin", "/bin"})
    if (::access((fs::path(dir) / program).c_str(), X_OK) == 0) return (fs::path(dir) / program).string();
  return "";
}

long MemoryMegabytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  long kb = 0;
  while (in >> key >> kb)
    if (key == "MemTotal:") return kb / 1024;
  return 2048;
}

// Ports from the process id, so that two test runs on one machine do not meet.
int BasePort() { return 20000 + static_cast<int>(::getpid() % 20000) * 2; }

}  // namespace

bool LocalSlurm::Start(const fs::path& dir, std::string& why) {
  for (const char* p : {"munged", "slurmctld", "slurmd", "sbatch", "scontrol"})
    if (Which(p).empty()) {
      why = std::string(p) + " is not installed (Debian packages munge and slurm-wlm; tools/setup.sh installs them)";
      return false;
    }
  if (::geteuid() != 0) {
    why = "the Slurm daemons need root here (SlurmdUser=root starts the jobs)";
    return false;
  }
  dir_ = dir;
  fs::create_directories(dir / "state");
  fs::create_directories(dir / "spool");
  {
    std::ofstream key(dir / "munge.key", std::ios::binary);
    std::ifstream random("/dev/urandom", std::ios::binary);
    std::vector<char> bytes(1024);
    random.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    key.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  fs::permissions(dir / "munge.key", fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
  const std::string socket = (dir / "munge.socket").string();
  munged_ = SpawnQuietly({Which("munged"), "--foreground", "--force", "-S", socket, "--key-file", (dir / "munge.key").string(),
                          "--log-file", (dir / "munged.log").string(), "--pid-file", (dir / "munged.pid").string(),
                          "--seed-file", (dir / "munged.seed").string()});
  char host[256] = {0};
  ::gethostname(host, sizeof host - 1);
  std::string node = host;
  node = node.substr(0, node.find('.'));
  const int port = BasePort();
  conf_ = dir / "slurm.conf";
  std::ofstream conf(conf_);
  conf << "ClusterName=metricsfmtest\nSlurmctldHost=" << node << "(127.0.0.1)\nSlurmUser=root\nSlurmdUser=root\n"
       << "AuthType=auth/munge\nAuthInfo=socket=" << socket << "\nCredType=cred/munge\n"
       << "StateSaveLocation=" << (dir / "state").string() << "\nSlurmdSpoolDir=" << (dir / "spool").string() << "\n"
       << "SlurmctldPidFile=" << (dir / "slurmctld.pid").string() << "\nSlurmdPidFile=" << (dir / "slurmd.pid").string() << "\n"
       << "SlurmctldLogFile=" << (dir / "slurmctld.log").string() << "\nSlurmdLogFile=" << (dir / "slurmd.log").string() << "\n"
       << "SlurmctldPort=" << port << "\nSlurmdPort=" << port + 1 << "\n"
       << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nJobAcctGatherType=jobacct_gather/none\n"
       << "AccountingStorageType=accounting_storage/none\nJobCompType=jobcomp/none\nMpiDefault=none\nReturnToService=2\n"
       << "SchedulerType=sched/backfill\nSelectType=select/cons_tres\nSelectTypeParameters=CR_Core_Memory\n"
       << "MinJobAge=3600\n"  // finished jobs stay visible to scontrol for the test's checks
       << "NodeName=" << node << " NodeAddr=127.0.0.1 CPUs=" << std::max(1u, std::thread::hardware_concurrency())
       << " RealMemory=" << MemoryMegabytes() * 8 / 10 << " State=UNKNOWN\n"
       << "PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n";
  conf.close();
  ::setenv("SLURM_CONF", conf_.c_str(), 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  slurmctld_ = SpawnQuietly({Which("slurmctld"), "-D", "-i", "-f", conf_.string()});
  slurmd_ = SpawnQuietly({Which("slurmd"), "-D", "-f", conf_.string()});
  for (int i = 0; i < 120; ++i) {
    const std::string node_state = Capture({Which("scontrol"), "-o", "show", "node"});
    if (node_state.find("State=IDLE") != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  why = "the node did not become idle in 30 s; slurmctld.log:\n" + Tail(dir / "slurmctld.log", 8) + "slurmd.log:\n" +
        Tail(dir / "slurmd.log", 8) + "munged.log:\n" + Tail(dir / "munged.log", 4);
  return false;
}

LocalSlurm::~LocalSlurm() {
  if (!conf_.empty()) RunTool({Which("scancel"), "--quiet", "--user=root"});
  for (pid_t* pid : {&slurmd_, &slurmctld_, &munged_}) {
    if (*pid <= 0) continue;
    ::kill(*pid, SIGTERM);
    int status = 0;
    for (int i = 0; i < 100 && ::waitpid(*pid, &status, WNOHANG) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (::waitpid(*pid, &status, WNOHANG) == 0) {
      ::kill(*pid, SIGKILL);
      ::waitpid(*pid, &status, 0);
    }
  }
}

std::string LocalSlurm::JobStates(const std::string& job) const {
  const std::string text = Capture({Which("scontrol"), "-o", "show", "job", job});
  static const std::regex kTask(R"(ArrayJobId=(\d+) ArrayTaskId=(\d+).*?JobState=(\S+).*?ExitCode=(\S+))");
  std::istringstream in(text);
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_search(line, m, kTask)) rows.push_back(m[1].str() + "_" + m[2].str() + " " + m[3].str() + " " + m[4].str());
  }
  std::sort(rows.begin(), rows.end());
  std::string out;
  for (const auto& r : rows) out += r + "\n";
  return out;
}

bool LocalSlurm::WaitForJob(const std::string& job, double timeout_s) const {
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < timeout_s) {
    const std::string states = JobStates(job);
    if (!states.empty() && states.find("PENDING") == std::string::npos && states.find("RUNNING") == std::string::npos &&
        states.find("CONFIGURING") == std::string::npos && states.find("COMPLETING") == std::string::npos)
      return true;
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  return false;
}

}  // namespace metricsfm::test
