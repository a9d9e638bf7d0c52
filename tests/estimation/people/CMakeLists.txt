carenav_test(test_people
  SOURCES
    test_leg_detector.cpp
    test_gm_phd.cpp
    test_people_tracker.cpp
  LIBS carenav::estimation carenav_test_alloc_hook)
