#pragma once
// A child process for the multi-process tests: fork + execv of a built binary with its
// arguments; killed (SIGKILL) on destruction if it still runs, so no test leaves one behind.
// And RunCommand: a shell command run to its end, its stdout returned.

#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

namespace fg::testing {

class ChildProcess {
 public:
  explicit ChildProcess(std::vector<std::string> args, bool quiet_stdout = false) {
    pid_ = fork();
    if (pid_ == 0) {
      if (quiet_stdout) {
        if (FILE* null = std::fopen("/dev/null", "w")) dup2(fileno(null), STDOUT_FILENO);
      }
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~ChildProcess() {
    if (running()) Kill(SIGKILL);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool started() const { return pid_ > 0; }
  bool running() const { return pid_ > 0 && !reaped_; }
  pid_t pid() const { return pid_; }

  /// Reaps the process if it has exited (without waiting or signalling); @returns running().
  bool Poll() {
    if (running() && waitpid(pid_, &status_, WNOHANG) == pid_) reaped_ = true;
    return running();
  }
  void Signal(int signal) {
    if (running()) ::kill(pid_, signal);
  }
  /// Sends `signal` and waits up to `timeout` for the exit (SIGKILL after). @returns the wait status.
  int Kill(int signal, std::chrono::milliseconds timeout = std::chrono::milliseconds(10000)) {
    Signal(signal);
    return Wait(timeout);
  }
  /// Waits up to `timeout` for the exit (SIGKILL after, status -1). @returns the wait status.
  int Wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running()) {
      if (waitpid(pid_, &status_, WNOHANG) == pid_) {
        reaped_ = true;
        break;
      }
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid_, SIGKILL);
        waitpid(pid_, &status_, 0);
        reaped_ = true;
        status_ = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return status_;
  }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

/// Runs a shell command to its end; returns its stdout, *status gets its exit status (as
/// pclose reports it; −1 if it could not start).
inline std::string RunCommand(const std::string& command, int* status) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) {
    *status = -1;
    return out;
  }
  char buffer[4096];
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) out += buffer;
  *status = pclose(pipe);
  return out;
}

}  // namespace fg::testing
