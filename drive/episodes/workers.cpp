#include "drive/episodes/workers.h"

#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <map>
#include <nlohmann/json.hpp>
#include <tuple>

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

std::vector<EpisodeOutcome> run_from_source(EpisodeSource& source, int workers, const EpisodeFn& fn,
                                            const ProgressFn& progress, int total) {
  ALVINN_CHECK(workers >= 1);
  std::vector<EpisodeOutcome> out;          // finished, in that order
  std::map<int, EpisodeOutcome> started;    // by index: attempts and failures so far
  std::deque<std::pair<int, int>> retries;  // (index, attempt): before any new episode
  bool more = true;                         // the source may hand out more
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

  const int serve_ms = source.serve_every_ms();
  for (;;) {
    while (bad_input.empty() && static_cast<int>(running.size()) < workers) {
      int index = 0, attempt = 0;
      if (!retries.empty()) {
        std::tie(index, attempt) = retries.front();
        retries.pop_front();
      } else if (more) {
        const auto next = source.take();
        if (!next) {
          more = false;
          break;
        }
        index = next->first;
        ALVINN_CHECK(started.count(index) == 0);
        EpisodeOutcome& o = started[index];
        o.index = index;
        o.seed = next->second;
      } else {
        break;
      }
      const std::uint64_t seed = started.at(index).seed;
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
        child_main(fds[1], fn, index, seed, attempt);
      }
      close(fds[1]);
      running.push_back({pid, fds[0], index, attempt, {}});
      ++started.at(index).attempts;
    }
    if (running.empty()) break;

    std::vector<pollfd> pfds;
    for (const auto& r : running) pfds.push_back({r.fd, POLLIN, 0});
    const int ready = poll(pfds.data(), pfds.size(), serve_ms);
    if (ready < 0) {
      if (errno == EINTR) continue;
      throw Error("workers", std::string("poll failed: ") + std::strerror(errno));
    }
    if (serve_ms >= 0) source.serve();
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
      EpisodeOutcome& o = started.at(r.index);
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
          retries.emplace_front(index, 1);
          continue;
        }
      }
      if (!bad_input.empty()) continue;
      out.push_back(std::move(o));
      started.erase(index);
      ++done;
      if (progress) progress(out.back(), done, total);
    }
    if (!bad_input.empty()) {
      stop_all();
      throw Error(bad_input);
    }
  }
  return out;
}

namespace {

// The episodes of run_in_workers: all of them, in index order.
class InOrder final : public EpisodeSource {
 public:
  explicit InOrder(const std::vector<std::uint64_t>& seeds) : seeds_(seeds) {}
  std::optional<std::pair<int, std::uint64_t>> take() override {
    if (next_ >= seeds_.size()) return std::nullopt;
    const int index = static_cast<int>(next_);
    return std::make_pair(index, seeds_[next_++]);
  }

 private:
  const std::vector<std::uint64_t>& seeds_;
  std::size_t next_ = 0;
};

}  // namespace

std::vector<EpisodeOutcome> run_in_workers(const std::vector<std::uint64_t>& seeds, int workers,
                                           const EpisodeFn& fn, const ProgressFn& progress) {
  const int total = static_cast<int>(seeds.size());
  std::vector<EpisodeOutcome> out(seeds.size());
  for (int i = 0; i < total; ++i) {
    out[i].index = i;
    out[i].seed = seeds[i];
  }
  InOrder source(seeds);
  for (EpisodeOutcome& o : run_from_source(source, workers, fn, progress, total)) {
    const auto i = static_cast<std::size_t>(o.index);
    out[i] = std::move(o);
  }
  return out;
}

}  // namespace alvinn::drive
