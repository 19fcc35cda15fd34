#include "common/ranks.h"

#include <cstring>
#include <utility>

#include "common/error.h"

namespace alvinn {
namespace {
Ranks* g_ranks = nullptr;
RankTraffic g_traffic;
bool g_agreed_stop = false;
SharedPathFn g_shared_path;
}  // namespace

Ranks* process_ranks() { return g_ranks; }
void set_process_ranks(Ranks* ranks) { g_ranks = ranks; }
int process_rank() { return g_ranks ? g_ranks->rank() : 0; }
int process_rank_count() { return g_ranks ? g_ranks->size() : 1; }
RankTraffic& rank_traffic() { return g_traffic; }
bool& ranks_agreed_to_stop() { return g_agreed_stop; }
void set_shared_output_path(SharedPathFn fn) { g_shared_path = std::move(fn); }
const SharedPathFn& shared_output_path() { return g_shared_path; }

void Ranks::all_gather_fixed(const void* mine, std::size_t bytes, void* all) {
  const std::vector<std::string> got =
      all_gather(std::string(static_cast<const char*>(mine), bytes));
  char* out = static_cast<char*>(all);
  for (const std::string& g : got) {
    ALVINN_CHECK(g.size() == bytes);
    std::memcpy(out, g.data(), bytes);
    out += bytes;
  }
}

void Ranks::send(int, const std::string&) {
  throw Error("ranks", "these ranks have no point-to-point messages");
}

std::optional<std::pair<int, std::string>> Ranks::receive(bool) {
  throw Error("ranks", "these ranks have no point-to-point messages");
}

void append_field(std::string& out, std::string_view field) {
  const std::uint64_t n = field.size();
  char len[sizeof n];
  std::memcpy(len, &n, sizeof n);
  out.append(len, sizeof n);
  out.append(field);
}

std::string_view take_field(std::string_view& in) {
  std::uint64_t n = 0;
  if (in.size() < sizeof n) throw Error("ranks", "a message from another rank is cut short");
  std::memcpy(&n, in.data(), sizeof n);
  in.remove_prefix(sizeof n);
  if (in.size() < n) throw Error("ranks", "a message from another rank is cut short");
  const std::string_view f = in.substr(0, n);
  in.remove_prefix(n);
  return f;
}

}  // namespace alvinn
