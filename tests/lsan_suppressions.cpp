// LeakSanitizer suppressions, linked into every test executable of an ALVINN_SANITIZE build
// (tests/CMakeLists.txt): what stays allocated at exit there belongs to third-party libraries,
// not to us. Mesa's libOSMesa keeps per-process and per-framebuffer state it never frees
// (allocated inside OSMesaMakeCurrent); SUMO's XML parser, Xerces-C, keeps its memory manager's
// blocks and its transcoder (with ICU's converter) after a network is loaded in-process;
// HDF5 1.10.8 loses the object header it was loading (H5C_protect, ~56 bytes) when H5Fopen
// fails on a corrupt file (found by the episode-file fuzzer, docs/RELIABILITY.md).
// LeakSanitizer calls these hooks of the executable; the fuzz harnesses link them too. The
// statistics of suppressions used are not printed: a command test compares what alvinn
// printed, and a sanitized alvinn links these too (tools/CMakeLists.txt).

extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libOSMesa.so\nleak:libxerces-c\nleak:libhdf5\n";
}

extern "C" const char* __lsan_default_options();
extern "C" const char* __lsan_default_options() { return "print_suppressions=0"; }
