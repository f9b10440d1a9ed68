#include "metricsfm/pipeline/colmap_runner.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <deque>
#include <mutex>
#include <fstream>
#include <regex>
#include <sstream>

#include "metricsfm/error.hpp"
#include "metricsfm/peak_memory.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

std::atomic<bool> g_interrupted{false};

void OnSigint(int) { g_interrupted = true; }

// Installs our SIGINT handler while any child runs and restores the previous one when the last
// ends: the batch pool runs several children at once, from several threads.
class SigintGuard {
 public:
  SigintGuard() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (users_++ > 0) return;
    struct sigaction sa {};
    sa.sa_handler = OnSigint;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &previous_);
    g_interrupted = false;
  }
  ~SigintGuard() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (--users_ == 0) sigaction(SIGINT, &previous_, nullptr);
  }

 private:
  static inline std::mutex mutex_;
  static inline int users_ = 0;
  static inline struct sigaction previous_ {};
};


bool IsExecutable(const fs::path& p) { return fs::is_regular_file(p) && ::access(p.c_str(), X_OK) == 0; }

}  // namespace

std::string ShellQuote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,+@%") == std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

int RunProcess(const std::vector<std::string>& argv, const fs::path& log,
               const std::function<void(const std::string&)>& on_line,
               const std::vector<std::string>& extra_env) {
  if (argv.empty()) throw Error(ErrorKind::kInternal, "RunProcess: empty command");
  std::ofstream log_out;
  if (!log.empty()) {
    if (log.has_parent_path()) fs::create_directories(log.parent_path());
    log_out.open(log, std::ios::app);
    if (!log_out) throw Error(ErrorKind::kBadInput, log.string() + ": cannot open log for writing");
  }

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw Error(ErrorKind::kInternal, std::string("pipe: ") + std::strerror(errno));

  // Build argv/envp before fork: only async-signal-safe calls are allowed in the child.
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  std::vector<std::string> env_storage;
  for (char** e = environ; *e; ++e) {
    bool overridden = false;
    for (const auto& x : extra_env) {
      const auto eq = x.find('=');
      if (std::strncmp(*e, x.c_str(), eq + 1) == 0) overridden = true;
    }
    if (!overridden) env_storage.emplace_back(*e);
  }
  for (const auto& x : extra_env) env_storage.push_back(x);
  std::vector<char*> cenv;
  for (auto& e : env_storage) cenv.push_back(e.data());
  cenv.push_back(nullptr);

  SigintGuard guard;
  const pid_t pid = ::fork();
  if (pid < 0) throw Error(ErrorKind::kInternal, std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::setpgid(0, 0);  // own process group, so that we decide when it stops
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    ::execve(cargv[0], cargv.data(), cenv.data());
    const char msg[] = "exec failed\n";
    [[maybe_unused]] auto n = ::write(STDERR_FILENO, msg, sizeof msg - 1);
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  ::close(fds[1]);

  std::string pending;
  char buf[8192];
  bool killed = false;
  auto emit = [&](const std::string& line) {
    if (log_out) log_out << line << '\n';
    if (on_line) on_line(line);
  };
  for (;;) {
    if (g_interrupted && !killed) {
      ::kill(-pid, SIGINT);
      killed = true;
    }
    pollfd pfd{fds[0], POLLIN, 0};
    const int pr = ::poll(&pfd, 1, 200);
    if (pr < 0 && errno == EINTR) continue;
    if (pr <= 0) continue;
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    pending.append(buf, static_cast<std::size_t>(n));
    std::size_t start = 0;
    for (std::size_t nl; (nl = pending.find_first_of("\n\r", start)) != std::string::npos; start = nl + 1)
      if (nl > start) emit(pending.substr(start, nl - start));
    pending.erase(0, start);
  }
  if (!pending.empty()) emit(pending);
  ::close(fds[0]);

  int status = 0;
  struct rusage usage {};
  while (::wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
    if (g_interrupted && !killed) { ::kill(-pid, SIGINT); killed = true; }
  }
  NoteChildPeakKb(usage.ru_maxrss);  // the stage's peak memory counts the programs it ran
  if (g_interrupted) {
    if (log_out) log_out << "# interrupted by the user\n";
    throw Error(ErrorKind::kInterrupted, "interrupted: " + argv[0] + " stopped");
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

ColmapInfo ParseColmapBanner(const std::string& text) {
  ColmapInfo info;
  std::istringstream in(text);
  std::string line;
  static const std::regex kVersion(R"(COLMAP\s+([0-9]+(\.[0-9]+)*(-dev)?))");
  while (std::getline(in, line)) {
    std::smatch m;
    if (info.version.empty() && std::regex_search(line, m, kVersion)) {
      info.version = m[1];
      info.banner = line;
    }
    if (line.find("with CUDA") != std::string::npos) info.has_cuda = true;
  }
  return info;
}

fs::path ColmapRunner::Locate(const std::string& explicit_binary) {
  // A path the user typed is their input (exit 3, naming the flag); one from the environment is the
  // machine's setup (exit 7).
  auto check = [](const fs::path& p, const std::string& origin) {
    if (!IsExecutable(p)) {
      if (origin == "--colmap") ThrowBadInput("--colmap", "", p.string() + " is not an executable colmap program");
      throw Error(ErrorKind::kExternalTool, p.string() + " (from " + origin + ") is not an executable colmap program");
    }
    return p;
  };
  if (!explicit_binary.empty()) return check(explicit_binary, "--colmap");
  if (const char* env = std::getenv("METRICSFM_COLMAP"); env && *env) return check(env, "METRICSFM_COLMAP");
  if (const char* path = std::getenv("PATH")) {
    std::istringstream dirs(path);
    std::string dir;
    while (std::getline(dirs, dir, ':'))
      if (!dir.empty() && IsExecutable(fs::path(dir) / "colmap")) return fs::path(dir) / "colmap";
  }
  throw Error(ErrorKind::kExternalTool,
              "colmap not found on PATH: install it (tools/setup.sh installs Debian's colmap package), "
              "or pass --colmap PATH, or set METRICSFM_COLMAP");
}

ColmapRunner::ColmapRunner(fs::path log_dir, const std::string& explicit_binary)
    : log_dir_(std::move(log_dir)) {
  info_.binary = Locate(explicit_binary);
  std::string text;
  const int rc = RunProcess({info_.binary.string(), "-h"}, {}, [&](const std::string& l) { text += l + "\n"; },
                            {"QT_QPA_PLATFORM=offscreen"});
  const auto parsed = ParseColmapBanner(text);
  if (parsed.version.empty()) {
    const std::string what = info_.binary.string() + " -h (exit " + std::to_string(rc) +
                             ") does not print a COLMAP version: is it COLMAP?";
    if (!explicit_binary.empty()) ThrowBadInput("--colmap", "", what);
    throw Error(ErrorKind::kExternalTool, what);
  }
  info_.version = parsed.version;
  info_.banner = parsed.banner;
  info_.has_cuda = parsed.has_cuda;
}

std::string ColmapRunner::CommandLine(const std::string& command, const std::vector<std::string>& args) const {
  std::string s = ShellQuote(info_.binary.string()) + " " + ShellQuote(command);
  for (const auto& a : args) s += " " + ShellQuote(a);
  return s;
}

void ColmapRunner::Run(const std::string& step, const std::string& command,
                       const std::vector<std::string>& args, const ColmapRunOptions& options) const {
  const fs::path log = log_dir_ / (step + ".log");
  fs::create_directories(log_dir_);
  {
    std::ofstream out(log, std::ios::trunc);
    const std::time_t now = std::time(nullptr);
    char when[64];
    std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
    out << "# metricsfm step: " << step << "\n# started: " << when << "\n# colmap: " << info_.banner
        << "\n# command: QT_QPA_PLATFORM=offscreen " << CommandLine(command, args) << "\n";
  }
  std::vector<std::string> argv{info_.binary.string(), command};
  argv.insert(argv.end(), args.begin(), args.end());
  std::deque<std::string> tail;
  const int rc = RunProcess(argv, log, [&](const std::string& line) {
    tail.push_back(line);
    if (static_cast<int>(tail.size()) > options.tail_lines) tail.pop_front();
    if (options.echo) std::fprintf(stderr, "  [colmap %s] %s\n", command.c_str(), line.c_str());
    if (options.on_line) options.on_line(line);
  }, {"QT_QPA_PLATFORM=offscreen"});
  {
    std::ofstream out(log, std::ios::app);
    out << "# exit status: " << rc << "\n";
  }
  if (rc != 0) {
    std::string msg = "step '" + step + "': colmap " + command + " failed with exit status " + std::to_string(rc) +
                      " (log: " + log.string() + "); its last lines:";
    for (const auto& l : tail) msg += "\n    " + l;
    throw Error(ErrorKind::kExternalTool, msg);
  }
}

}  // namespace metricsfm
