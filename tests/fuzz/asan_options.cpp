// AddressSanitizer's defaults for the fuzz harnesses and their corpus replays (sanitized
// builds): a malloc() that cannot succeed returns NULL, as glibc's does, instead of aborting.
// libhdf5 asks for sizes it read from a corrupt file (0xb7b7b7b7b7b7b7b7 bytes) and fails
// cleanly when refused (the episode-file fuzzer's finding-libhdf5-huge-malloc-*). Our own
// code is still held to account: a failed operator new reports and aborts (it never returns
// NULL), and libFuzzer's -malloc_limit_mb catches any allocation above 2 GiB.
// ASAN_OPTIONS in the environment still overrides this.

extern "C" const char* __asan_default_options();
extern "C" const char* __asan_default_options() { return "allocator_may_return_null=1"; }
