#pragma once
// The qocsim binary (QOCSIM_BINARY) run as a user runs it: its exit code and its output.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace qocsim::testing {

struct Outcome {
  int code;
  std::string output;  // stdout and stderr
};

inline Outcome Qocsim(const std::string& args) {
  const std::string cmd = std::string(QOCSIM_BINARY) + " " + args + " 2>&1 </dev/null";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), pipe) != nullptr) out += buf.data();
  const int status = pclose(pipe);
  return {WEXITSTATUS(status), out};
}

}  // namespace qocsim::testing
