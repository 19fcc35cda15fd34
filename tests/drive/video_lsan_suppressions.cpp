// LeakSanitizer suppressions for drive_video_test (ALVINN_SANITIZE builds): what stays
// allocated at exit belongs to third-party libraries, not to us — Mesa's libOSMesa keeps
// per-process and per-framebuffer state (see tests/render/lsan_suppressions.cpp) and SUMO's
// XML parser, Xerces-C, keeps its transcoder (with ICU's converter) after the network load.

extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libOSMesa.so\nleak:libxerces-c\n";
}
