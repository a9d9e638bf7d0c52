# Unit tests of the runtime primitives: quick and deterministic.
carenav_test(test_rt_primitives
  SOURCES test_clock.cpp test_histogram.cpp test_spsc_queue.cpp test_mailbox.cpp
          test_periodic_loop.cpp test_thread_settings.cpp test_safety_latch.cpp
  LIBS carenav::rt)
# Multi-threaded stress tests (ctest -L stress); also run under ThreadSanitizer.
carenav_test(test_rt_stress
  SOURCES test_spsc_queue_stress.cpp test_mailbox_stress.cpp test_histogram_stress.cpp
  LIBS carenav::rt
  LABELS stress)
add_subdirectory(devices)
