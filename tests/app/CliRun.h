// tests/app: running the bsvr executable as a user does — one command line, stdout and stderr
// together, the exit code.
#pragma once
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <sys/wait.h>

namespace bsvr::test {

struct CmdResult {
  int code = -1;
  std::string output;  // stdout + stderr
};

// `env` is prefixed to the command line (e.g. "DISPLAY= ").
inline CmdResult runBsvr(const std::string& args, const std::string& env = "") {
  const std::string cmd = env + " \"" BSVR_EXE "\" " + args + " 2>&1";
  CmdResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// A path quoted for the shell.
inline std::string quoted(const std::filesystem::path& p) { return "\"" + p.string() + "\""; }

}  // namespace bsvr::test
