#include "tb/process.hpp"

#include <cstdio>
#include <sys/wait.h>
#include <unistd.h>

namespace clothsoc::tb {

int run_program(const std::vector<std::string>& argv, bool quiet_stdout) {
  if (argv.empty()) {
    return -1;
  }
  std::fflush(nullptr); // nothing buffered is written twice by the child
  const pid_t pid = ::fork();
  if (pid < 0) {
    return -1;
  }
  if (pid == 0) {
    if (quiet_stdout && std::freopen("/dev/null", "w", stdout) == nullptr) {
      ::_exit(127);
    }
    std::vector<char*> args;
    for (const std::string& s : argv) {
      args.push_back(const_cast<char*>(s.c_str()));
    }
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) < 0) {
    return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

} // namespace clothsoc::tb
