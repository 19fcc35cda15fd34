#include "common/problems.h"

#include "common/error.h"

namespace alvinn {

void Problems::add_all(const std::vector<std::string>& more) {
  list_.insert(list_.end(), more.begin(), more.end());
}

std::string Problems::message() const {
  if (list_.size() == 1) return list_.front();
  std::string msg = std::to_string(list_.size()) + " problems:";
  for (const auto& p : list_) msg += "\n  - " + p;
  return msg;
}

void Problems::throw_if_any(const std::string& source) const {
  if (!list_.empty()) throw Error(source, message());
}

}  // namespace alvinn
