# rt: the only module that knows threads, clocks, queues and scheduling (DESIGN §1).
set(RT_PRIMITIVE_SOURCES
  # --- runtime primitives (clocks, loop, queues, mailboxes, thread settings, histograms) ---
  src/clock.cpp
  src/histogram.cpp
  src/periodic_loop.cpp
  src/thread_settings.cpp
)
set(RT_CONTROLLER_SOURCES
  # --- controller assembly, configuration loading, reports ---
  src/version.cpp
)
carenav_module(rt
  SOURCES ${RT_PRIMITIVE_SOURCES} ${RT_CONTROLLER_SOURCES}
  PUBLIC_DEPS carenav::core Threads::Threads Boost::headers)
target_compile_definitions(carenav_rt PRIVATE CARENAV_VERSION="${PROJECT_VERSION}")
