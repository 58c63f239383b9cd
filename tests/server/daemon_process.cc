#include "daemon_process.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "clients/server_metrics.h"

#include "test_scene_text.h"

namespace hapfem::server::testing {
std::string DaemonConfigText(const std::string& daemon_sections) {
  return "[metrics]\nhttp_port = 0\nlog_interval_s = 1.0\n" + daemon_sections + kSmallBeamScene;
}

std::string OrganDaemonConfigText() {
  const std::string configs = HAPFEM_CONFIGS_DIR;
  std::ifstream in(configs + "/organ.toml");
  std::string scene((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string relative = "\"organ/", absolute = "\"" + configs + "/organ/";
  for (size_t at = 0; (at = scene.find(relative, at)) != std::string::npos; at += absolute.size())
    scene.replace(at, relative.size(), absolute);
  return "[metrics]\nhttp_port = 0\nlog_interval_s = 1.0\n" + scene;
}

DaemonProcess::DaemonProcess(const std::string& config_text, Start expect, uint16_t udp_port) {
  char pattern[] = "/tmp/hapfemd-test-XXXXXX";
  directory_ = mkdtemp(pattern);
  const std::filesystem::path config = directory_ / "hapfemd.toml";
  std::ofstream(config) << config_text;

  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) {
    ADD_FAILURE() << "pipe";
    return;
  }
  pid_ = fork();
  if (pid_ == 0) {
    dup2(pipe_fds[1], STDERR_FILENO);
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    const std::string port = std::to_string(udp_port);
    execl(HAPFEMD_PATH, HAPFEMD_PATH, "--config", config.c_str(), "--port", port.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  close(pipe_fds[1]);
  log_fd_ = pipe_fds[0];
  fcntl(log_fd_, F_SETFL, O_NONBLOCK);

  // "listening on udp 127.0.0.1:P[, metrics http 127.0.0.1:Q]" (no std::regex: GCC 12 warns
  // falsely in it under the sanitizers).
  const std::string udp = "listening on udp 127.0.0.1:", http = ", metrics http 127.0.0.1:";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{log_fd_, POLLIN, 0};
    poll(&p, 1, 100);
    ReadLog();
    const size_t at = log_.find(udp);
    const size_t end = at == std::string::npos ? at : log_.find('\n', at);
    if (end != std::string::npos) {
      const std::string line = log_.substr(at, end - at);
      udp_port_ = static_cast<uint16_t>(std::stoi(line.substr(udp.size())));
      if (const size_t h = line.find(http); h != std::string::npos)
        http_port_ = static_cast<uint16_t>(std::stoi(line.substr(h + http.size())));
      return;
    }
    int status;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      ReadLog();
      exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      if (expect == Start::kExpectRunning) ADD_FAILURE() << "hapfemd exited at start-up:\n" << log_;
      return;
    }
  }
  ADD_FAILURE() << "hapfemd did not report its ports:\n" << log_;
}

DaemonProcess::~DaemonProcess() {
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  if (log_fd_ >= 0) close(log_fd_);
  std::error_code ignored;
  std::filesystem::remove_all(directory_, ignored);
}

const std::string& DaemonProcess::ReadLog() {
  char buffer[4096];
  ssize_t n;
  while (log_fd_ >= 0 && (n = read(log_fd_, buffer, sizeof buffer)) > 0) log_.append(buffer, n);
  return log_;
}

size_t DaemonProcess::UnreadLogBytes() const {
  int bytes = 0;
  return log_fd_ >= 0 && ioctl(log_fd_, FIONREAD, &bytes) == 0 ? static_cast<size_t>(bytes) : 0;
}

size_t DaemonProcess::LogPipeCapacity() const {
  const int bytes = log_fd_ >= 0 ? fcntl(log_fd_, F_GETPIPE_SZ) : -1;
  return bytes > 0 ? static_cast<size_t>(bytes) : 0;
}

void DaemonProcess::Signal(int signal) {
  if (pid_ > 0) kill(pid_, signal);
}

int DaemonProcess::WaitForExit(int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (pid_ > 0 && std::chrono::steady_clock::now() < deadline) {
    ReadLog();  // a daemon stopping writes its last lines: a full pipe would hold it up
    int status;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      ReadLog();
      exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return exit_status_;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return -1;
}

int RunHapfemd(const std::vector<std::string>& arguments, int timeout_ms, std::string* output) {
  return RunProgram(HAPFEMD_PATH, arguments, timeout_ms, output);
}

int RunProgram(const std::string& path, const std::vector<std::string>& arguments, int timeout_ms,
               std::string* output) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipe_fds[1], STDOUT_FILENO);
    dup2(pipe_fds[1], STDERR_FILENO);
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    std::vector<char*> argv{const_cast<char*>(path.c_str())};
    for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(path.c_str(), argv.data());
    _exit(127);
  }
  close(pipe_fds[1]);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  int status = 0;
  bool exited = false;
  char buffer[4096];
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{pipe_fds[0], POLLIN, 0};
    if (poll(&p, 1, 20) > 0) {
      const ssize_t n = read(pipe_fds[0], buffer, sizeof buffer);
      if (n > 0) output->append(buffer, n);
    }
    if (waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
  }
  if (!exited) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  ssize_t n;
  while ((n = read(pipe_fds[0], buffer, sizeof buffer)) > 0) output->append(buffer, n);
  close(pipe_fds[0]);
  return exited && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int BindLoopbackUdp(uint16_t* port) {
  const int s = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof a;
  if (s < 0 || bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      getsockname(s, reinterpret_cast<sockaddr*>(&a), &length) != 0) {
    ADD_FAILURE() << "cannot bind a UDP socket on 127.0.0.1";
    if (s >= 0) close(s);
    return -1;
  }
  *port = ntohs(a.sin_port);
  return s;
}

std::string HttpGet(uint16_t port, const std::string& path) {
  return client::HttpGet("127.0.0.1", port, path);
}

}  // namespace hapfem::server::testing
