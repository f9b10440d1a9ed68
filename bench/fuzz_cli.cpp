// The CLI fuzzer: random argument vectors built from the program's real flags (ListFlags) and
// hostile values (NaN, Inf, negative, huge, empty, unicode and newline paths, garbage files), each
// run in a forked child of one process (no exec, so thousands per minute). A run must end with exit
// 0, 2, 3, 4 or 5 and, when it fails, exactly one error line "metricsfm: ..." on stderr; a signal,
// another exit code, a stack trace or a multi-line error is a finding, saved to the output folder
// as a shell-quoted command line. A run still working after --timeout seconds is killed and counted
// (a valid command doing real work), not a finding.
// Usage: fuzz_cli [--runs N] [--seed S] [--timeout SECONDS] [--out DIR]
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "metricsfm/cli.hpp"

namespace fs = std::filesystem;
using metricsfm::cli::FlagInfo;

namespace {

struct Outcome {
  int rc = 0;          // exit status, or -signal
  bool timed_out = false;
  std::string err;     // stderr
};

// Values for flags: numbers at and past every edge, lists, and paths (all relative: the fuzzer
// runs inside its scratch folder and never names a path outside it).
const std::vector<std::string> kNumbers = {"0", "1", "-1", "2", "3", "7", "16", "255", "256", "257", "100000", "-100000",
                                           "1e308", "-1e308", "1e-308", "nan", "NaN", "-nan", "inf", "-inf", "Infinity",
                                           "0.5", "-0.0", "1e999", "99999999999999999999", "0x10", "1,2", "abc", "",
                                           " 1", "1 ", "+3", "3.", ".5", "1e", "--", "-"};
const std::vector<std::string> kLists = {"1,2,3,4", "nan,1,2,3", "1e308,1e308,320,240", "500,320,240", "1,,2", ",",
                                         "0,0,0,0", "-1,-1,-1,-1", "inf,1,1,1", "600,320,240,0.1,0.2", "a,b"};
const std::vector<std::string> kPaths = {"ws", "ws2", "out", "sub/dir", "missing/deep/x", "\xce\xba\xce\xbf\xcf\x85\xce\xb6\xce\xaf\xce\xbd\xce\xb1 \xe2\x98\x83",
                                         " lead", "new\nline", "junk.ply", "junk.jpg", "junk.txt", "junk.json", "empty_dir",
                                         "images", "scene/images", "scene/scan.ply", "scene/truth.json", "", ".", "..//ws",
                                         "-", "--", "a\"b'c$(x)", "\xff\xfe.ply", std::string(300, 'a'), "ws/report.json"};
const std::vector<std::string> kWords = {"run", "reconstruct", "align", "scale", "evaluate", "synth", "convert", "info",
                                         "--help", "--version", "-h", "demo", "default", "video", "collection", "walk",
                                         "auto", "cpu", "colmap", "identity", "poses", "us", "eu", "ply", "txt", "bin",
                                         "PINHOLE", "SIMPLE_RADIAL", "OPENCV", "nope", "\xe2\x98\x83", "--no-such-flag", "=", "-j"};

std::string Pick(std::mt19937& rng, const std::vector<std::string>& v) {
  return v[std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng)];
}

std::string ValueFor(std::mt19937& rng, const FlagInfo& f) {
  const int r = std::uniform_int_distribution<int>(0, 9)(rng);
  const std::string& t = f.value_type;
  if (r == 0) return Pick(rng, kWords);
  if (t.find("INT") != std::string::npos || t.find("FLOAT") != std::string::npos || t.find("UINT") != std::string::npos)
    return r < 8 ? Pick(rng, kNumbers) : Pick(rng, kPaths);
  if (f.names.front().find("params") != std::string::npos || f.names.front().find("up") != std::string::npos)
    return Pick(rng, kLists);
  return r < 6 ? Pick(rng, kPaths) : r < 8 ? Pick(rng, kWords) : Pick(rng, kNumbers);
}

std::vector<std::string> RandomArgs(std::mt19937& rng, const std::vector<FlagInfo>& flags,
                                    const std::vector<std::string>& commands) {
  std::vector<std::string> args = {"metricsfm"};
  const int shape = std::uniform_int_distribution<int>(0, 19)(rng);
  const std::string command = shape == 0 ? Pick(rng, kWords) : Pick(rng, commands);
  if (shape != 1) args.push_back(command);
  const int n = std::uniform_int_distribution<int>(0, 6)(rng);
  std::vector<const FlagInfo*> mine;
  for (const auto& f : flags)
    if (f.command.empty() || f.command == command) mine.push_back(&f);
  for (int i = 0; i < n && !mine.empty(); ++i) {
    const FlagInfo& f = *mine[std::uniform_int_distribution<std::size_t>(0, mine.size() - 1)(rng)];
    const std::string name = f.names[std::uniform_int_distribution<std::size_t>(0, f.names.size() - 1)(rng)];
    const int form = std::uniform_int_distribution<int>(0, 9)(rng);
    if (!f.takes_value) {
      args.push_back(form == 0 ? name + "=" + Pick(rng, kNumbers) : name);
    } else if (form == 0 && name.rfind("--", 0) == 0) {
      args.push_back(name + "=" + ValueFor(rng, f));
    } else if (form == 1) {
      args.push_back(name);  // a value missing
    } else {
      args.push_back(name);
      args.push_back(ValueFor(rng, f));
    }
  }
  if (std::uniform_int_distribution<int>(0, 3)(rng) == 0) args.push_back("--quiet");
  return args;
}

Outcome RunOne(const std::vector<std::string>& args, double timeout_s) {
  int pipefd[2];
  if (::pipe(pipefd) != 0) std::abort();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(pipefd[0]);
    ::dup2(pipefd[1], 2);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int rc = metricsfm::cli::Main(static_cast<int>(args.size()), argv.data());
    std::fflush(stderr);
    ::_exit(rc);
  }
  ::close(pipefd[1]);
  Outcome out;
  const auto start = std::chrono::steady_clock::now();
  char buf[4096];
  for (;;) {
    const double left = timeout_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (left <= 0) {
      ::kill(pid, SIGKILL);
      out.timed_out = true;
      break;
    }
    pollfd p{pipefd[0], POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left * 1000) + 1) <= 0) continue;
    const ssize_t n = ::read(pipefd[0], buf, sizeof buf);
    if (n <= 0) break;
    if (out.err.size() < 65536) out.err.append(buf, static_cast<std::size_t>(n));
  }
  ::close(pipefd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  out.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  return out;
}

// Error lines of a failed run: "metricsfm: ..." lines other than warnings, with progress removed.
int ErrorLines(const std::string& err) {
  int n = 0;
  std::size_t start = 0;
  while (start < err.size()) {
    std::size_t end = err.find('\n', start);
    if (end == std::string::npos) end = err.size();
    const std::string line = err.substr(start, end - start);
    if (line.rfind("metricsfm: ", 0) == 0 && line.rfind("metricsfm: warning:", 0) != 0) ++n;
    start = end + 1;
  }
  return n;
}

// Why an outcome is a finding, or "" when it is not.
std::string Finding(const Outcome& o) {
  if (o.timed_out) return "";
  if (o.rc < 0) return "signal " + std::to_string(-o.rc);
  if (o.rc != 0 && o.rc != 2 && o.rc != 3 && o.rc != 4 && o.rc != 5) return "exit code " + std::to_string(o.rc);
  for (const char* bad : {"terminate called", "Assertion", "*** Check failure", "Segmentation fault", "stack trace"})
    if (o.err.find(bad) != std::string::npos) return std::string("output holds '") + bad + "'";
  if (o.rc != 0 && o.rc != 2 && ErrorLines(o.err) != 1) return std::to_string(ErrorLines(o.err)) + " error lines";
  // CLI11's usage errors add no second line either.
  if (o.rc == 2 && ErrorLines(o.err) != 1) return std::to_string(ErrorLines(o.err)) + " usage lines";
  return "";
}

std::string Quoted(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) {
    std::string q = "'";
    for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    s += (s.empty() ? "" : " ") + q + "'";
  }
  return s;
}

// The scratch folder's fixed inputs: garbage files named like inputs, a tiny valid scene.
void PrepareScratch(const fs::path& dir) {
  fs::create_directories(dir / "empty_dir");
  fs::create_directories(dir / "images");
  for (const char* f : {"junk.ply", "junk.jpg", "junk.txt", "junk.json", "images/a.jpg", "images/b.png"})
    std::ofstream(dir / f) << "ply\nformat ascii 1.0\nelement vertex 99999999999\nend_header\n";
  std::vector<std::string> synth = {"metricsfm", "synth", "--out", "scene", "--images", "3", "--width", "64",
                                    "--height", "48", "--quiet"};
  RunOne(synth, 120);
}

}  // namespace

int main(int argc, char** argv) {
  long runs = 10000;
  unsigned seed = 1;
  double timeout_s = 5;
  fs::path out = "bench/out/fuzz/cli";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--runs") runs = std::stol(v);
    else if (a == "--seed") seed = static_cast<unsigned>(std::stoul(v));
    else if (a == "--timeout") timeout_s = std::stod(v);
    else if (a == "--out") out = v;
  }
  out = fs::absolute(out);
  fs::remove_all(out);
  const fs::path scratch = out / "scratch";
  fs::create_directories(scratch);
  fs::current_path(scratch);
  PrepareScratch(scratch);

  const std::vector<FlagInfo> flags = metricsfm::cli::ListFlags();
  std::vector<std::string> commands;
  for (const auto& f : flags)
    if (!f.command.empty() && (commands.empty() || commands.back() != f.command)) commands.push_back(f.command);
  std::mt19937 rng(seed);
  std::map<int, long> by_rc;
  long timeouts = 0, findings = 0;
  std::ofstream found(out / "findings.txt");
  const auto start = std::chrono::steady_clock::now();
  for (long i = 0; i < runs; ++i) {
    const std::vector<std::string> args = RandomArgs(rng, flags, commands);
    const Outcome o = RunOne(args, timeout_s);
    if (o.timed_out) ++timeouts;
    else ++by_rc[o.rc];
    const std::string why = Finding(o);
    if (!why.empty()) {
      ++findings;
      found << why << ": " << Quoted(args) << "\n" << o.err << "\n----\n";
      std::fprintf(stderr, "fuzz_cli: finding (%s): %s\n", why.c_str(), Quoted(args).c_str());
    }
    // Workspaces pile up between runs (as a user's would), but not without bound.
    if (i % 500 == 499)
      for (const char* w : {"ws", "ws2", "out", "sub"}) fs::remove_all(scratch / w);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("fuzz_cli: %ld argument vectors in %.0f s (%.0f/s), %ld findings, %ld still working after %.0f s\n", runs,
              seconds, static_cast<double>(runs) / seconds, findings, timeouts, timeout_s);
  std::printf("fuzz_cli: exit codes:");
  for (const auto& [rc, n] : by_rc) std::printf(" %d:%ld", rc, n);
  std::printf("\n");
  return findings == 0 ? 0 : 1;
}
