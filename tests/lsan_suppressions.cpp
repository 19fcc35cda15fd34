// LeakSanitizer suppressions, linked into every test executable of an ALVINN_SANITIZE build
// (tests/CMakeLists.txt): what stays allocated at exit there belongs to third-party libraries,
// not to us. Mesa's libOSMesa keeps per-process and per-framebuffer state it never frees
// (allocated inside OSMesaMakeCurrent); SUMO's XML parser, Xerces-C, keeps its memory manager's
// blocks and its transcoder (with ICU's converter) after a network is loaded in-process.
// LeakSanitizer calls this hook of the executable.

extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libOSMesa.so\nleak:libxerces-c\n";
}
