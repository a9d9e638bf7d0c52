#pragma once
// Shared by the OpenNI2 probe programs (child processes of the OpenNI2 tests).
// Include in exactly one source file of a probe: it defines the sanitizer hooks.
#include <dlfcn.h>

#include <cstdio>

// Under AddressSanitizer: OpenNI2 2.2 and its Dummy driver leak at shutdown
// (about 9 KB for initialize() + shutdown() alone, plus the Dummy driver's
// OniDeviceInfo from every tryDevice). Suppress leaks whose allocation stack
// runs through those two libraries, nothing else; full unwinding is needed
// because they are built without frame pointers. Unused in other builds.
extern "C" const char* __lsan_default_suppressions() { return "leak:libOpenNI2.so\nleak:libDummyDevice.so\n"; }
extern "C" const char* __asan_default_options() { return "fast_unwind_on_malloc=0"; }

namespace carenav::testing {

/// Prints `openni2_library=<path of the loaded libOpenNI2>` ("?" when unknown).
inline void print_openni2_library() {
  Dl_info info{};
  void* sym = dlsym(RTLD_DEFAULT, "oniInitialize");
  if (sym != nullptr && dladdr(sym, &info) != 0 && info.dli_fname != nullptr) {
    std::printf("openni2_library=%s\n", info.dli_fname);
  } else {
    std::printf("openni2_library=?\n");
  }
}

}  // namespace carenav::testing
