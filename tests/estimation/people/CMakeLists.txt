carenav_test(test_people
  SOURCES
    test_leg_detector.cpp
    test_gm_phd.cpp
    test_people_tracker.cpp
    test_leg_classifier.cpp
  LIBS carenav::estimation opencv_core opencv_ml carenav_test_alloc_hook)
