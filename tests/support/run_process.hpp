// Test helper: runs a command line, captures exit code, stdout and stderr (test side only).
#pragma once

#include <sys/wait.h>

#include <unistd.h>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace dosekit::test {

struct ProcessResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// Runs `cmd` through /bin/sh with stdout and stderr captured to temporary files.
inline ProcessResult run_process(const std::string& cmd) {
  char out_tpl[] = "/tmp/dosekit_test_outXXXXXX";
  char err_tpl[] = "/tmp/dosekit_test_errXXXXXX";
  int fo = mkstemp(out_tpl);
  int fe = mkstemp(err_tpl);
  close(fo);
  close(fe);
  std::string full = cmd + " >" + out_tpl + " 2>" + err_tpl + " </dev/null";
  int status = std::system(full.c_str());
  ProcessResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_file(out_tpl);
  r.err = read_file(err_tpl);
  std::remove(out_tpl);
  std::remove(err_tpl);
  return r;
}

#ifdef DOSEKIT_EXE
/// Runs the dosekit executable under test with `args`.
inline ProcessResult run_dosekit(const std::string& args) {
  return run_process(std::string(DOSEKIT_EXE) + " " + args);
}
#endif

}  // namespace dosekit::test
