#include "test/support/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace naostack::test {

std::string bin(const std::string& name)
{
  const char* dir = std::getenv("NAOSTACK_BIN_DIR");
  if (!dir || !*dir) throw std::runtime_error("NAOSTACK_BIN_DIR is not set (run the test through ctest)");
  return std::string(dir) + "/" + name;
}

int domain(int offset)
{
  const char* d = std::getenv("NAOSTACK_DOMAIN");
  if (!d || !*d) throw std::runtime_error("NAOSTACK_DOMAIN is not set (run the test through ctest)");
  return std::atoi(d) + offset;
}

std::map<std::string, std::string> dds_env(int offset, const std::string& robot)
{
  return {{"NAOSTACK_DOMAIN", std::to_string(domain(offset))}, {"NAOSTACK_ROBOT", robot}};
}

TempDir::TempDir(const std::string& prefix)
{
  std::string templ = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
  if (!mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed");
  path_ = templ;
}

TempDir::~TempDir()
{
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

void TempDir::write(const std::string& name, const std::string& content) const
{
  std::filesystem::create_directories((path_ / name).parent_path());
  std::ofstream out(path_ / name);
  out << content;
}

Process::Process(std::vector<std::string> argv, std::map<std::string, std::string> env)
{
  const std::string out = (dir_ / "stdout").string();
  const std::string err = (dir_ / "stderr").string();
  // Everything the child needs is built before fork(): the test has DDS threads, so between
  // fork() and exec() the child may only call async-signal-safe functions (no malloc, no setenv).
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    if (!env.count(kv.substr(0, kv.find('=')))) env_strings.push_back(kv);
  }
  for (const auto& [k, v] : env) env_strings.push_back(k + "=" + v);
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  std::vector<char*> envp;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  sigset_t none;
  sigemptyset(&none);
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    setpgid(0, 0);
    const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int devnull = open("/dev/null", O_RDONLY);
    dup2(o, 1);
    dup2(e, 2);
    dup2(devnull, 0);
    // Unblock what the test may have blocked, so the child gets SIGTERM.
    sigprocmask(SIG_SETMASK, &none, nullptr);
    execve(args[0], args.data(), envp.data());
    _exit(127);
  }
}

Process::~Process()
{
  if (!exited_) stop();
}

bool Process::running()
{
  if (exited_) return false;
  const pid_t r = waitpid(pid_, &status_, WNOHANG);
  if (r == pid_) exited_ = true;
  return !exited_;
}

void Process::signal(int sig)
{
  if (!exited_) ::kill(pid_, sig);
}

int Process::wait(std::chrono::milliseconds timeout)
{
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (running()) {
    if (std::chrono::steady_clock::now() > end) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (WIFEXITED(status_)) return WEXITSTATUS(status_);
  if (WIFSIGNALED(status_)) return 128 + WTERMSIG(status_);
  return -1;
}

int Process::stop(std::chrono::milliseconds grace)
{
  signal(SIGTERM);
  int rc = wait(grace);
  if (rc < 0) {
    signal(SIGKILL);
    rc = wait(std::chrono::milliseconds(5000));
  }
  return rc;
}

std::string Process::out() const { return read_file(dir_ / "stdout"); }
std::string Process::err() const { return read_file(dir_ / "stderr"); }

bool wait_until(const std::function<bool()>& cond, std::chrono::milliseconds timeout)
{
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!cond()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

std::string read_file(const std::filesystem::path& p)
{
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace naostack::test
