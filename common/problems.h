#pragma once
// The one problem collector: validation gathers every problem of an input (a config, a
// scenario, a suite, command-line options) and reports them together, in one format:
//   SOURCE: the problem                          (one)
//   SOURCE: 3 problems:\n  - first\n  - second   (several)

#include <string>
#include <vector>

namespace alvinn {

// Collects the problems of one input, one sentence each (no "SOURCE: " prefix).
class Problems {
 public:
  // Adds one problem.
  void add(std::string problem) { list_.push_back(std::move(problem)); }
  // Adds `problem` when `ok` is false; returns ok.
  bool need(bool ok, std::string problem) {
    if (!ok) add(std::move(problem));
    return ok;
  }
  // Adds every problem of `more`, in order.
  void add_all(const std::vector<std::string>& more);

  bool empty() const { return list_.empty(); }
  const std::vector<std::string>& list() const { return list_; }

  // The message in the house format above, without the source.
  std::string message() const;
  // Throws alvinn::Error(source, message()) when there is any problem.
  void throw_if_any(const std::string& source) const;

 private:
  std::vector<std::string> list_;
};

}  // namespace alvinn
