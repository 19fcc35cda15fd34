// LeakSanitizer suppressions for the render tests (ALVINN_SANITIZE builds): Mesa's
// libOSMesa keeps per-process and per-framebuffer state it never frees (allocated inside
// OSMesaMakeCurrent); that is Mesa's, not ours. LSan calls this hook of the executable.

extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }
