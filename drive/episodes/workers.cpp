#include "drive/episodes/workers.h"

#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <nlohmann/json.hpp>

#include "common/error.h"

namespace alvinn::drive {
namespace {

struct Running {
  pid_t pid = -1;
  int fd = -1;
  int index = 0;
  int attempt = 0;
  std::string data;
};

// Everything a child does: run, answer with one JSON line, exit without running destructors
// of the parent's state (atexit handlers, static objects).
[[noreturn]] void child_main(int fd, const EpisodeFn& fn, int index, std::uint64_t seed,
                             int attempt) {
  std::string msg;
  int code = 0;
  try {
    msg = "{\"ok\":" + episode_result_to_json(fn(index, seed, attempt)) + "}";
  } catch (const Error& e) {
    msg = nlohmann::json{{"bad_input", e.what()}}.dump();
    code = 3;
  } catch (const std::exception& e) {
    msg = nlohmann::json{{"failure", std::string("exception: ") + e.what()}}.dump();
    code = 4;
  }
  const char* p = msg.data();
  std::size_t left = msg.size();
  while (left > 0) {
    const ssize_t n = write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) _exit(5);
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  close(fd);
  _exit(code);
}

}  // namespace

std::string describe_exit_status(int st) {
  if (WIFSIGNALED(st)) {
    return "killed by signal " + std::to_string(WTERMSIG(st)) + " (" + strsignal(WTERMSIG(st)) +
           ")";
  }
  if (WIFEXITED(st)) return "exited with status " + std::to_string(WEXITSTATUS(st));
  return "ended with wait status " + std::to_string(st);
}

std::vector<EpisodeOutcome> run_in_workers(const std::vector<std::uint64_t>& seeds, int workers,
                                           const EpisodeFn& fn, const ProgressFn& progress) {
  ALVINN_CHECK(workers >= 1);
  const int total = static_cast<int>(seeds.size());
  std::vector<EpisodeOutcome> out(seeds.size());
  for (int i = 0; i < total; ++i) {
    out[i].index = i;
    out[i].seed = seeds[i];
  }
  std::deque<std::pair<int, int>> queue;  // (index, attempt)
  for (int i = 0; i < total; ++i) queue.emplace_back(i, 0);
  std::vector<Running> running;
  int done = 0;
  std::string bad_input;

  auto stop_all = [&]() {
    for (auto& r : running) {
      kill(r.pid, SIGKILL);
      int st = 0;
      waitpid(r.pid, &st, 0);
      close(r.fd);
    }
    running.clear();
  };
  // However this ends (a failed pipe, fork or poll, a progress callback that throws), no
  // worker outlives the call: one blocked writing a result nobody reads would hold the
  // scratch folder's guard, and with it the command, forever.
  struct StopOnExit {
    decltype(stop_all)& stop;
    ~StopOnExit() { stop(); }
  } stop_on_exit{stop_all};

  while ((!queue.empty() || !running.empty())) {
    while (bad_input.empty() && !queue.empty() && static_cast<int>(running.size()) < workers) {
      const auto [index, attempt] = queue.front();
      queue.pop_front();
      int fds[2];
      if (pipe(fds) != 0)
        throw Error("workers", std::string("pipe failed: ") + std::strerror(errno));
      std::fflush(stdout);
      std::fflush(stderr);
      const pid_t parent = getpid();
      const pid_t pid = fork();
      if (pid < 0) {
        const int err = errno;
        close(fds[0]);
        close(fds[1]);
        throw Error("workers", std::string("fork failed: ") + std::strerror(err));
      }
      if (pid == 0) {
        // A worker dies with its parent (kill -9, SIGTERM, a crash): it must never go on
        // writing into a run nobody runs any more. The check after prctl catches a parent
        // that died before it.
        if (prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || getppid() != parent) _exit(6);
        close(fds[0]);
        for (const auto& r : running) close(r.fd);
        close_inherited_file_locks();  // a dataset's lock goes when the command goes
        child_main(fds[1], fn, index, seeds[index], attempt);
      }
      close(fds[1]);
      running.push_back({pid, fds[0], index, attempt, {}});
      ++out[index].attempts;
    }
    if (running.empty()) break;

    std::vector<pollfd> pfds;
    for (const auto& r : running) pfds.push_back({r.fd, POLLIN, 0});
    if (poll(pfds.data(), pfds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      throw Error("workers", std::string("poll failed: ") + std::strerror(errno));
    }
    for (std::size_t k = pfds.size(); k-- > 0;) {
      if (!(pfds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Running& r = running[k];
      char buf[65536];
      const ssize_t n = read(r.fd, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n > 0) {
        r.data.append(buf, static_cast<std::size_t>(n));
        continue;
      }
      // End of data: the child is done (or dead).
      close(r.fd);
      int st = 0;
      while (waitpid(r.pid, &st, 0) < 0 && errno == EINTR) {
      }
      EpisodeOutcome& o = out[r.index];
      std::string failure;
      if (WIFEXITED(st) && (WEXITSTATUS(st) == 0 || WEXITSTATUS(st) == 3 || WEXITSTATUS(st) == 4)) {
        try {
          const auto j = nlohmann::json::parse(r.data);
          if (j.contains("ok")) {
            o.result = episode_result_from_json(j["ok"].dump());
            o.ok = true;
          } else if (j.contains("bad_input")) {
            bad_input = j["bad_input"].get<std::string>();
          } else {
            failure = j.value("failure", std::string("unknown failure"));
          }
        } catch (const std::exception& e) {
          failure =
              std::string("unreadable result (") + e.what() + "), " + describe_exit_status(st);
        }
      } else {
        failure = describe_exit_status(st);
      }
      const int index = r.index, attempt = r.attempt;
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
      if (!failure.empty()) {
        o.failures.push_back("attempt " + std::to_string(attempt + 1) + ": " + failure);
        if (attempt == 0) {
          queue.emplace_front(index, 1);
          continue;
        }
      }
      if (!bad_input.empty()) continue;
      ++done;
      if (progress) progress(o, done, total);
    }
    if (!bad_input.empty()) {
      stop_all();
      throw Error(bad_input);
    }
  }
  return out;
}

}  // namespace alvinn::drive
