// LeakSanitizer's built-in suppressions for the asan preset (compiled into
// every test executable; tools/cli/main.cc has the same for `spot`):
// allocations third-party libraries keep until exit by design.
//   fontconfig: its caches, filled by cairo's text rendering (tools/sim/plot.cc).
extern "C" const char* __lsan_default_suppressions() { return "leak:libfontconfig.so\n"; }
