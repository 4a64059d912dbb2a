// The flight side as a child process: spawn dosekit-flight, watch it, kill it, reap it.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace dosekit::hil {

class FlightProcess {
 public:
  /// fork + execv(exe, args). stdout/stderr of the child go to `log_path` (or /dev/null if
  /// empty). Throws LinkError if the fork fails; an exec failure shows as exit code 127.
  FlightProcess(const std::string& exe, const std::vector<std::string>& args,
                const std::string& log_path);
  ~FlightProcess();  ///< kills and reaps a child still running
  FlightProcess(const FlightProcess&) = delete;
  FlightProcess& operator=(const FlightProcess&) = delete;

  [[nodiscard]] pid_t pid() const { return m_pid; }
  /// A pidfd that polls readable when the child exits (-1 where the kernel has none).
  [[nodiscard]] int pidfd() const { return m_pidfd; }
  /// Non-blocking: has the child exited? (reaps it once)
  [[nodiscard]] bool exited();
  /// Waits up to timeout_ms for the exit; true if it exited.
  bool wait_for_exit(int timeout_ms);
  /// SIGKILL (no-op if already reaped).
  void kill_now();
  /// Exit code as a shell shows it: code, or 128 + signal. Only valid after exited().
  [[nodiscard]] std::optional<int> exit_code() const { return m_exit_code; }
  /// "exit code 3" / "killed by signal 9 (Killed)".
  [[nodiscard]] std::string describe_exit() const;

 private:
  pid_t m_pid = -1;
  int m_pidfd = -1;
  std::optional<int> m_exit_code;
  int m_raw_status = 0;
};

/// Finds dosekit-flight: $DOSEKIT_FLIGHT_EXE, then next to the running executable, then
/// ../hil_sim/ relative to it (the build tree), then the path compiled in. "" if none.
std::string find_flight_executable();

}  // namespace dosekit::hil
