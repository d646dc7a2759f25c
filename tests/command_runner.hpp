#pragma once
// Runs the built `touchaffect` binary as a user would (tests of the command line): exit code,
// stdout and stderr, captured through files in a scratch directory.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace ta::testing {

struct CommandResult {
  int code = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline bool touchaffectBuilt() {
  return !std::string(TOUCHAFFECT_BINARY).empty() && std::filesystem::exists(TOUCHAFFECT_BINARY);
}

// `args` is appended to the command line as is (quote paths); stdin is /dev/null.
inline CommandResult runTouchaffect(const std::string& args,
                                    const std::filesystem::path& scratchDir) {
  const std::filesystem::path out = scratchDir / "stdout", err = scratchDir / "stderr";
  const std::string cmd = std::string("'") + TOUCHAFFECT_BINARY + "' " + args + " >'" +
                          out.string() + "' 2>'" + err.string() + "' </dev/null";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace ta::testing
