// _alvinn: the compiled half of the Python package. It starts and talks to worker processes
// (alvinn-py-worker, tools/python/worker_main.cpp) over pipes in the format of wire.h, with
// the GIL released while it waits, so that several environments step at the same time.
// It links none of the project's libraries (they are built without -fPIC, and libsumo
// allows one simulation per process anyway): all the work happens in the workers.

#include <pybind11/pybind11.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

#include "tools/python/wire.h"

namespace py = pybind11;

namespace alvinn::python {
namespace {

// One worker process and the two pipes to it. Not thread-safe (one Python caller at a time).
class Worker {
 public:
  // Starts `executable` (the worker) with fds 3 and 4 as its request and reply pipes; every
  // other descriptor of this process is closed in the child (other workers' pipes too, so
  // that each worker sees end of file when its own Worker closes).
  explicit Worker(const std::string& executable) {
    int req[2], rep[2];
    if (pipe2(req, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    if (pipe2(rep, O_CLOEXEC) != 0) {
      close(req[0]);
      close(req[1]);
      throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    }
    const std::string parent = std::to_string(getpid());
    const pid_t pid = fork();
    if (pid < 0) {
      const int err = errno;
      for (int fd : {req[0], req[1], rep[0], rep[1]}) close(fd);
      throw std::runtime_error(std::string("fork: ") + std::strerror(err));
    }
    if (pid == 0) {
      // Only async-signal-safe calls between fork and exec.
      // Through descriptors above 4 first: a pipe end may itself be 3 or 4 (and dup2 onto
      // itself would keep its close-on-exec flag).
      const int in = fcntl(req[0], F_DUPFD, 10), out = fcntl(rep[1], F_DUPFD, 10);
      if (in < 0 || out < 0 || dup2(in, kRequestFd) < 0 || dup2(out, kReplyFd) < 0) _exit(126);
      syscall(SYS_close_range, kReplyFd + 1, ~0U, 0);
      const char* argv[] = {executable.c_str(), parent.c_str(), nullptr};
      execv(executable.c_str(), const_cast<char* const*>(argv));
      _exit(127);
    }
    close(req[0]);
    close(rep[1]);
    pid_ = pid;
    to_ = req[1];
    from_ = rep[0];
    reader_ = MessageReader(from_);
  }
  ~Worker() { close_now(); }
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  void send(const std::string& header, const std::string& payload) {
    if (to_ < 0) throw std::runtime_error("the worker process is closed");
    bool ok;
    {
      py::gil_scoped_release release;
      ok = send_message(to_, header, payload);
    }
    if (!ok) throw std::runtime_error(gone());
  }

  py::tuple receive() {
    if (from_ < 0) throw std::runtime_error("the worker process is closed");
    std::string header, payload;
    bool ok;
    {
      py::gil_scoped_release release;
      ok = reader_.receive(header, payload);
    }
    if (!ok) throw std::runtime_error(gone());
    return py::make_tuple(py::str(header), py::bytes(payload));
  }

  // An environment's step request (wire.h: header "step", the curvature as 8 bytes).
  void send_step(double curvature_per_m) {
    char payload[sizeof(double)];
    std::memcpy(payload, &curvature_per_m, sizeof payload);
    send(std::string(kStepHeader), std::string(payload, sizeof payload));
  }

  // send_step and receive in one call, with the GIL released once (Env.step's round trip).
  py::tuple step(double curvature_per_m) {
    if (to_ < 0 || from_ < 0) throw std::runtime_error("the worker process is closed");
    char request[sizeof(double)];
    std::memcpy(request, &curvature_per_m, sizeof request);
    std::string header, payload;
    bool ok;
    {
      py::gil_scoped_release release;
      ok = send_message(to_, kStepHeader, std::string_view(request, sizeof request)) &&
           reader_.receive(header, payload);
    }
    if (!ok) throw std::runtime_error(gone());
    return py::make_tuple(py::str(header), py::bytes(payload));
  }

  // Ends the worker: end of file on its request pipe, then waits for it.
  void close_now() {
    if (to_ >= 0) ::close(to_);
    if (from_ >= 0) ::close(from_);
    to_ = from_ = -1;
    if (pid_ > 0) {
      int st = 0;
      py::gil_scoped_release release;
      while (waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
      }
      pid_ = -1;
    }
  }

  // Kills the worker now (SIGKILL) and reaps it.
  void kill_now() {
    if (pid_ > 0) ::kill(pid_, SIGKILL);
    close_now();
  }

  int pid() const { return pid_; }

 private:
  // Why the worker stopped answering: its exit status (it is reaped here).
  std::string gone() {
    std::string why = "the worker process stopped answering";
    if (pid_ > 0) {
      ::close(to_);
      ::close(from_);
      to_ = from_ = -1;
      int st = 0;
      if (waitpid(pid_, &st, 0) == pid_) {
        if (WIFSIGNALED(st)) {
          why += " (killed by signal " + std::to_string(WTERMSIG(st)) + ", " +
                 strsignal(WTERMSIG(st)) + ")";
        } else if (WIFEXITED(st)) {
          why += " (exited with status " + std::to_string(WEXITSTATUS(st)) +
                 (WEXITSTATUS(st) == 127 ? ": its executable could not be started" : "") + ")";
        }
      }
      pid_ = -1;
    }
    return why;
  }

  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  MessageReader reader_;
};

}  // namespace
}  // namespace alvinn::python

PYBIND11_MODULE(_alvinn, m) {
  using alvinn::python::Worker;
  m.doc() = "alvinn's worker processes (used by the alvinn package; not a public API)";
  m.attr("__version__") = ALVINN_VERSION;
  py::class_<Worker>(m, "Worker")
      .def(py::init<const std::string&>(), py::arg("executable"))
      .def("send", &Worker::send, py::arg("header"), py::arg("payload") = py::bytes())
      .def("receive", &Worker::receive)
      .def("send_step", &Worker::send_step, py::arg("curvature_per_m"))
      .def("step", &Worker::step, py::arg("curvature_per_m"))
      .def("close", &Worker::close_now)
      .def("kill", &Worker::kill_now)
      .def_property_readonly("pid", &Worker::pid);
}
