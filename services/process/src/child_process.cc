#include "riderless/process/child_process.h"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <spdlog/spdlog.h>

extern char** environ;

namespace riderless::process {

std::string ExecutableDir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  std::string p(buf, static_cast<std::size_t>(n));
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? "." : p.substr(0, slash);
}

namespace {

std::string TempPath(const std::string& tag) {
  const char* tmp = std::getenv("TMPDIR");
  std::string dir = tmp != nullptr ? tmp : "/tmp";
  std::string templ = dir + "/riderless-" + tag + "-XXXXXX";
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  const int fd = ::mkstemp(buf.data());
  if (fd < 0) throw std::runtime_error("mkstemp failed");
  ::close(fd);
  return buf.data();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The calling thread on `cpus` while it lives, then back on the CPUs it had; no-op when empty.
class ScopedThreadCpus {
 public:
  ScopedThreadCpus(const std::vector<int>& cpus, const std::string& program) : active_(!cpus.empty()) {
    if (!active_) return;
    if (pthread_getaffinity_np(pthread_self(), sizeof before_, &before_) != 0) {
      throw std::runtime_error("cannot read this thread's CPUs to start " + program);
    }
    cpu_set_t want;
    CPU_ZERO(&want);
    for (const int cpu : cpus) {
      if (cpu < 0 || cpu >= CPU_SETSIZE) {
        throw std::runtime_error("cannot start " + program + " on CPU " + std::to_string(cpu) + ": no such CPU");
      }
      CPU_SET(cpu, &want);
    }
    if (const int rc = pthread_setaffinity_np(pthread_self(), sizeof want, &want); rc != 0) {
      throw std::runtime_error("cannot start " + program + " on CPUs " + CpuList(cpus) + ": " + std::strerror(rc));
    }
  }
  ~ScopedThreadCpus() {
    if (active_ && pthread_setaffinity_np(pthread_self(), sizeof before_, &before_) != 0) {
      // The next child would start on the narrowed mask: said, not thrown from a destructor.
      spdlog::warn("could not give this thread its CPUs back after starting a child on some");
    }
  }
  ScopedThreadCpus(const ScopedThreadCpus&) = delete;
  ScopedThreadCpus& operator=(const ScopedThreadCpus&) = delete;

 private:
  static std::string CpuList(const std::vector<int>& cpus) {
    std::string s;
    for (const int cpu : cpus) s += (s.empty() ? "" : ",") + std::to_string(cpu);
    return s;
  }
  bool active_;
  cpu_set_t before_{};
};

}  // namespace

ChildProcess::ChildProcess(std::vector<std::string> argv, std::map<std::string, std::string> env,
                           enum Stderr err, std::vector<int> cpus)
    : argv_(std::move(argv)) {
  // posix_spawn has no affinity attribute; the child's first thread inherits the spawning
  // thread's mask and every thread it makes inherits that, so the mask is this thread's for
  // the spawn (set first: a refusal leaves no file behind). The child starts on `cpus`, and
  // none of its threads runs elsewhere unless it moves one itself (--rt --cpu).
  const ScopedThreadCpus on(cpus, argv_[0]);
  out_path_ = TempPath("out");
  if (err == Stderr::kCapture) err_path_ = TempPath("err");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out_path_.c_str(), O_WRONLY | O_TRUNC, 0644);
  if (!err_path_.empty()) {
    posix_spawn_file_actions_addopen(&fa, 2, err_path_.c_str(), O_WRONLY | O_TRUNC, 0644);
  }
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);

  std::map<std::string, std::string> all;
  for (char** e = environ; *e != nullptr; ++e) {
    std::string kv = *e;
    const auto eq = kv.find('=');
    if (eq != std::string::npos) all[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  for (const auto& [k, v] : env) all[k] = v;
  std::vector<std::string> env_strings;
  for (const auto& [k, v] : all) env_strings.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<char*> args;
  for (auto& a : argv_) args.push_back(a.data());
  args.push_back(nullptr);

  const int rc = posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    ::unlink(out_path_.c_str());
    if (!err_path_.empty()) ::unlink(err_path_.c_str());
    throw std::runtime_error("cannot start " + argv_[0] + ": " + std::strerror(rc));
  }
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !exited_) Kill();
  ::unlink(out_path_.c_str());
  if (!err_path_.empty()) ::unlink(err_path_.c_str());
}

int ChildProcess::Wait(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!exited_) {
    int st = 0;
    const pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      exited_ = true;
      status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      break;
    }
    if (std::chrono::steady_clock::now() >= end) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return status_;
}

bool ChildProcess::Running() { return Wait(std::chrono::milliseconds(0)) == -1; }

int ChildProcess::Stop(int sig, std::chrono::milliseconds grace) {
  if (!exited_) ::kill(pid_, sig);
  const int rc = Wait(grace);
  if (rc != -1) return rc;
  Kill();
  return status_;
}

void ChildProcess::Kill() {
  if (exited_) return;
  ::kill(pid_, SIGKILL);
  Wait(std::chrono::milliseconds(5000));
}

std::string ChildProcess::Stdout() const { return ReadFile(out_path_); }
std::string ChildProcess::Stderr() const {
  return err_path_.empty() ? std::string() : ReadFile(err_path_);
}

std::vector<std::string> ChildProcess::StdoutLines() const {
  std::vector<std::string> lines;
  std::istringstream in(Stdout());
  for (std::string l; std::getline(in, l);) {
    if (!l.empty()) lines.push_back(l);
  }
  return lines;
}

std::string ChildProcess::Describe() const {
  std::string cmd;
  for (const auto& a : argv_) cmd += a + " ";
  return "command: " + cmd + "\n--- stdout ---\n" + Stdout() + "\n--- stderr ---\n" + Stderr();
}

}  // namespace riderless::process
