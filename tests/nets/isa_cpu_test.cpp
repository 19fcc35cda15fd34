// The default binary on CPUs this machine is not: qemu-user emulates an AVX2 CPU without
// AVX-512 (-cpu Haswell) and a baseline x86-64 without AVX (-cpu qemu64). The binary must
// start, choose the backend that CPU runs, run the kernels of that backend (a quick subset of
// nets_test), and refuse a forced backend the CPU lacks with ALVINN_ISA's message instead of
// dying with SIGILL. Registered only for builds whose generic code targets baseline x86-64.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

const std::string kAlvinn = std::string(ALVINN_BINARY_DIR) + "/tools/alvinn";
const std::string kNetsTest = std::string(ALVINN_BINARY_DIR) + "/tests/nets/nets_test";

struct Result {
  int status;  // exit status, -1 when killed by a signal
  std::string output;
};

// `qemu-x86_64 -cpu CPU COMMAND` with the test's own ALVINN_ISA dropped and env's
// assignments added, stdout and stderr together, without qemu's own warnings about CPU
// features it does not emulate (irrelevant here).
Result under_qemu(const std::string& cpu, const std::string& command, const std::string& env = "") {
  const std::string cmd =
      "env -u ALVINN_ISA " + env + " qemu-x86_64 -cpu " + cpu + " " + command + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return {-1, "popen failed"};
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) {
    if (std::string(buf).find("TCG doesn't support") == std::string::npos) out += buf;
  }
  const int st = pclose(pipe);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

class OtherCpus : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system("command -v qemu-x86_64 > /dev/null") != 0) {
      GTEST_SKIP() << "qemu-x86_64 (Debian qemu-user, tools/install-deps.sh) is not installed";
    }
  }
};

TEST_F(OtherCpus, EachRunsTheBinaryOnTheBackendItHas) {
  const Result haswell = under_qemu("Haswell", kAlvinn + " --version");
  EXPECT_EQ(haswell.status, 0) << haswell.output;
  EXPECT_NE(haswell.output.find("(kernels: avx2; available: avx2 eigen)"), std::string::npos)
      << haswell.output;
  const Result old = under_qemu("qemu64", kAlvinn + " --version");
  EXPECT_EQ(old.status, 0) << old.output;
  EXPECT_NE(old.output.find("(kernels: eigen; available: eigen)"), std::string::npos) << old.output;
}

TEST_F(OtherCpus, AForcedBackendTheCpuLacksIsAnErrorNotSigill) {
  const Result r = under_qemu("Haswell", kAlvinn + " --version", "ALVINN_ISA=avx512");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("alvinn: error: ALVINN_ISA: this CPU cannot run the avx512 kernels"),
            std::string::npos)
      << r.output;
  const Result old = under_qemu("qemu64", kAlvinn + " --version", "ALVINN_ISA=avx2");
  EXPECT_EQ(old.status, 1) << old.output;
  EXPECT_NE(old.output.find("cannot run the avx2 kernels"), std::string::npos) << old.output;
}

// nets_test's cases on each backend the emulated CPU runs (its parameterised suites list
// only those): transposes, the direct forward, whole networks, dense layers, selection.
TEST_F(OtherCpus, TheirBackendsPassAQuickSubsetOfTheNetsTests) {
  const std::string filter =
      " --gtest_brief=1 --gtest_filter=Isa.*:Backends/Transpose.*:"
      "Backends/ConvDirect.WhichGeometriesTakeTheKernels/*:Backends/ConvDirect.ForwardOfMany*:"
      "Backends/NetworkBackend.BatchResultsEqualSingleSampleResults/*:Backends/DenseBackend.*";
  for (const char* cpu : {"Haswell", "qemu64"}) {
    const Result r = under_qemu(cpu, kNetsTest + filter);
    EXPECT_EQ(r.status, 0) << cpu << ":\n" << r.output;
    EXPECT_NE(r.output.find("PASSED"), std::string::npos) << cpu << ":\n" << r.output;
    EXPECT_EQ(r.output.find("/avx512"), std::string::npos) << cpu << " listed AVX-512 cases";
  }
}

}  // namespace
