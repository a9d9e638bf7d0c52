carenav_test(test_core SOURCES test_pose.cpp test_random.cpp test_validation.cpp LIBS carenav::core)
