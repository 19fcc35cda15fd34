#pragma once
// A Google Benchmark reporter that prints the usual console output and then one table:
// one row per case, one column per implementation, and our ratio to each peer. Runs are
// named "<impl>/<case>" (Google Benchmark's "/min_time", "/real_time" suffixes dropped); the value
// compared is one user counter (higher = better), best over the repetitions, since on a shared
// machine interference only ever slows a run down.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace alvinn::tools::bench {

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  // order: the cases as rows, in this order (random interleaving reorders the runs).
  // impls: column names; impls[0] is ours, compared against every other one.
  // counter: the user counter to compare; unit: its label in the table header.
  RatioReporter(std::vector<std::string> order, std::vector<std::string> impls, std::string counter,
                std::string unit)
      : order_(std::move(order)),
        impls_(std::move(impls)),
        counter_(std::move(counter)),
        unit_(std::move(unit)) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.error_occurred) continue;
      const std::string name = run.benchmark_name();
      const auto slash = name.find('/');
      const auto it = run.counters.find(counter_);
      if (slash == std::string::npos || it == run.counters.end()) continue;
      // Google Benchmark appends "/min_time:…", "/real_time", "/repeats:…": not part of the case.
      const std::string key = name.substr(
          slash + 1,
          std::min({name.find("/min_time"), name.find("/real_time"), name.find("/repeats")}) -
              slash - 1);
      double& best = values_[key][name.substr(0, slash)];
      best = std::max(best, it->second.value);
    }
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\n%-36s", ("case [" + unit_ + ", best of repetitions]").c_str());
    for (const auto& impl : impls_) std::printf(" %11s", impl.c_str());
    for (std::size_t i = 1; i < impls_.size(); ++i) std::printf(" %9s", ("/" + impls_[i]).c_str());
    std::printf("\n");
    std::vector<double> log_sum(impls_.size(), 0.0);
    std::vector<int> count(impls_.size(), 0);
    for (const std::string& key : order_) {
      const auto row = values_.find(key);
      if (row == values_.end()) continue;  // filtered out
      std::printf("%-36s", key.c_str());
      for (const auto& impl : impls_) std::printf(" %11.4g", value(row->second, impl));
      const double ours = value(row->second, impls_[0]);
      for (std::size_t i = 1; i < impls_.size(); ++i) {
        const double peer = value(row->second, impls_[i]);
        if (ours > 0 && peer > 0) {
          std::printf(" %8.2fx", ours / peer);
          log_sum[i] += std::log(ours / peer);
          ++count[i];
        } else {
          std::printf(" %9s", "-");
        }
      }
      std::printf("\n");
    }
    for (std::size_t i = 1; i < impls_.size(); ++i) {
      if (count[i] == 0) continue;
      std::printf("geometric mean %s/%s over %d cases: %.2fx\n", impls_[0].c_str(),
                  impls_[i].c_str(), count[i], std::exp(log_sum[i] / count[i]));
    }
  }

 private:
  static double value(const std::map<std::string, double>& row, const std::string& impl) {
    const auto it = row.find(impl);
    return it == row.end() ? 0.0 : it->second;
  }

  std::vector<std::string> order_;
  std::vector<std::string> impls_;
  std::string counter_;
  std::string unit_;
  std::map<std::string, std::map<std::string, double>> values_;
};

}  // namespace alvinn::tools::bench
