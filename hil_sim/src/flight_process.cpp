// Child-process handling for the flight side (see flight_process.hpp).
#include "dosekit/hil/flight_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "dosekit/hil/udp.hpp"

namespace dosekit::hil {

FlightProcess::FlightProcess(const std::string& exe, const std::vector<std::string>& args,
                             const std::string& log_path) {
  std::vector<std::string> argv_s;
  argv_s.push_back(exe);
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  const std::string log = log_path.empty() ? "/dev/null" : log_path;

  m_pid = ::fork();
  if (m_pid < 0) throw LinkError(std::string("fork: ") + std::strerror(errno));
  if (m_pid == 0) {
    // Child: only async-signal-safe calls until exec.
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    const int in = ::open("/dev/null", O_RDONLY);
    if (in >= 0) {
      ::dup2(in, 0);
      ::close(in);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
#ifdef SYS_pidfd_open
  m_pidfd = static_cast<int>(::syscall(SYS_pidfd_open, m_pid, 0));
#endif
}

FlightProcess::~FlightProcess() {
  if (m_pid > 0 && !m_exit_code) {
    kill_now();
    wait_for_exit(2000);
  }
  if (m_pidfd >= 0) ::close(m_pidfd);
}

bool FlightProcess::exited() {
  if (m_exit_code) return true;
  int status = 0;
  const pid_t r = ::waitpid(m_pid, &status, WNOHANG);
  if (r == m_pid) {
    m_raw_status = status;
    m_exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return true;
  }
  return false;
}

bool FlightProcess::wait_for_exit(int timeout_ms) {
  if (exited()) return true;
  // Wait on a pidfd where the kernel has one (Linux >= 5.3): no polling loop needed.
  if (m_pidfd >= 0) {
    pollfd p{m_pidfd, POLLIN, 0};
    int r = 0;
    do {
      r = ::poll(&p, 1, timeout_ms);
    } while (r < 0 && errno == EINTR);
    return exited();
  }
  // Fallback: check every 5 ms up to the time-out (bounded).
  for (int waited = 0; waited < timeout_ms; waited += 5) {
    if (exited()) return true;
    timespec ts{0, 5'000'000};
    ::nanosleep(&ts, nullptr);
  }
  return exited();
}

void FlightProcess::kill_now() {
  if (m_pid > 0 && !m_exit_code) ::kill(m_pid, SIGKILL);
}

std::string FlightProcess::describe_exit() const {
  if (!m_exit_code) return "still running";
  if (WIFSIGNALED(m_raw_status)) {
    const int sig = WTERMSIG(m_raw_status);
    return "killed by signal " + std::to_string(sig) + " (" + ::strsignal(sig) + ")";
  }
  return "exit code " + std::to_string(*m_exit_code);
}

std::string find_flight_executable() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("DOSEKIT_FLIGHT_EXE"); env != nullptr && *env != '\0') {
    return env;
  }
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path dir = self.parent_path();
    for (const fs::path& cand :
         {dir / "dosekit-flight", dir / ".." / "hil_sim" / "dosekit-flight"}) {
      if (fs::exists(cand, ec)) return cand.lexically_normal().string();
    }
  }
#ifdef DOSEKIT_FLIGHT_EXE_PATH
  if (fs::exists(DOSEKIT_FLIGHT_EXE_PATH, ec)) return DOSEKIT_FLIGHT_EXE_PATH;
#endif
  return "";
}

}  // namespace dosekit::hil
