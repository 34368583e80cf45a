add_executable(system_tests atomic_file_test.cpp datalist_text_test.cpp clock_test.cpp
               message_window_test.cpp)
target_link_libraries(system_tests PRIVATE krcell_system krcell_vm GTest::gtest_main krcell_warnings)
gtest_discover_tests(system_tests TEST_PREFIX "system/" DISCOVERY_MODE PRE_TEST)
