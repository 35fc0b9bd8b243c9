#include "fmpc/experiments/process.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iterator>

extern char** environ;

namespace fmpc::experiments {

int run_process(const std::vector<std::string>& argv, const std::string& log) {
  if (argv.empty()) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> cargv;
  for (const std::string& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, cargv[0], &actions, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string run_plot_script(const std::string& python, const std::string& script,
                            const std::filesystem::path& dir, const std::string& stem) {
  namespace fs = std::filesystem;
  const fs::path log = dir / (fs::path(script).stem().string() + ".log");
  fs::remove(log);
  if (::access(python.c_str(), X_OK) != 0)
    return python +
           " not found or not executable (install Debian's python3 and python3-matplotlib: "
           "scripts/setup.sh)";
  if (run_process({python, "-c", "import matplotlib"}, log) != 0)
    return python + " has no matplotlib (install python3-matplotlib: scripts/setup.sh)";
  if (!fs::exists(script)) return "the plot script " + script + " is missing";
  if (run_process({python, script, dir.string()}, log) != 0) {
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    constexpr std::size_t kMaxChars = 2000;
    return script + " failed:\n" +
           (text.size() > kMaxChars ? "..." + text.substr(text.size() - kMaxChars) : text);
  }
  for (const std::string ext : {".png", ".svg"})
    if (!fs::exists(dir / (stem + ext)))
      return script + " did not write " + (dir / (stem + ext)).string();
  fs::remove(log);
  return "";
}

std::filesystem::path scripts_dir() { return FMPC_SCRIPTS_DIR; }

}  // namespace fmpc::experiments
