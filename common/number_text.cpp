#include "common/number_text.h"

#include <charconv>

#include "common/error.h"

namespace alvinn {

std::string shortest_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  ALVINN_CHECK(r.ec == std::errc());
  return std::string(buf, r.ptr);
}

}  // namespace alvinn
