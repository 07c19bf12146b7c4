#include "server_process.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cstring>

#include "absl/strings/str_cat.h"

namespace ella::tools::crashtest {

absl::StatusOr<ServerProcess> ServerProcess::Start(const std::string& binary,
                                                   const std::vector<std::string>& args) {
  int out[2];
  if (pipe(out) != 0) return absl::InternalError(absl::StrCat("pipe: ", std::strerror(errno)));
  std::vector<std::string> argv_strings = {binary, "--listen=127.0.0.1:0"};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_strings) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return absl::InternalError(absl::StrCat("fork: ", std::strerror(errno)));
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    close(out[0]);
    close(out[1]);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  close(out[1]);
  ServerProcess process;
  process.pid_ = pid;
  // The one stdout line: "ella-memory-server listening on HOST:PORT". The pipe stays open
  // until the kill, so the server never writes into a closed one.
  process.stdout_fd_ = out[0];
  std::string text;
  char c = 0;
  while (text.size() < 512 && read(out[0], &c, 1) == 1 && c != '\n') text.push_back(c);
  const bool got = !text.empty();
  const std::string marker = "listening on ";
  const size_t at = text.find(marker);
  if (!got || at == std::string::npos) {
    process.Kill();
    return absl::UnavailableError(absl::StrCat(binary, " did not start: ", text));
  }
  process.address_ = text.substr(at + marker.size());
  while (!process.address_.empty() && std::isspace(process.address_.back())) {
    process.address_.pop_back();
  }
  return process;
}

ServerProcess::ServerProcess(ServerProcess&& other) noexcept
    : pid_(other.pid_), stdout_fd_(other.stdout_fd_), address_(std::move(other.address_)) {
  other.pid_ = -1;
  other.stdout_fd_ = -1;
}

ServerProcess& ServerProcess::operator=(ServerProcess&& other) noexcept {
  if (this != &other) {
    Kill();
    pid_ = other.pid_;
    stdout_fd_ = other.stdout_fd_;
    address_ = std::move(other.address_);
    other.pid_ = -1;
    other.stdout_fd_ = -1;
  }
  return *this;
}

ServerProcess::~ServerProcess() { Kill(); }

void ServerProcess::Kill() {
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  if (stdout_fd_ >= 0) {
    close(stdout_fd_);
    stdout_fd_ = -1;
  }
}

}  // namespace ella::tools::crashtest
