# Unit tests of the I/O image, plugin host and the sim/analog/digin plugins.
# Test plugins go to their own directory, never into the production plugin directory.
set(KRCELL_IO_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/test-plugins)
krcell_add_plugin(test_lossy SOURCES plugins/lossy_plugin.cpp OUTPUT_DIR ${KRCELL_IO_TEST_PLUGIN_DIR})
krcell_add_plugin(test_badabi SOURCES plugins/bad_abi_plugin.cpp OUTPUT_DIR ${KRCELL_IO_TEST_PLUGIN_DIR})
krcell_add_plugin(test_noabi SOURCES plugins/no_abi_plugin.cpp OUTPUT_DIR ${KRCELL_IO_TEST_PLUGIN_DIR})

add_executable(krcell_io_tests
  test_image.cpp
  test_messages.cpp
  test_config.cpp
  test_host.cpp
  test_sim.cpp
  test_analog_scaling.cpp
  test_analog_iio.cpp
  test_digin.cpp)
target_link_libraries(krcell_io_tests PRIVATE krcell_io krcell_plugin_sim_static
                      krcell_plugin_digin_static krcell_plugin_analog_static
                      GTest::gtest_main krcell_warnings)
target_compile_definitions(krcell_io_tests PRIVATE
  KRCELL_IO_TEST_PLUGIN_DIR="${KRCELL_IO_TEST_PLUGIN_DIR}"
  KRCELL_IO_SOURCE_DIR="${KRCELL_SOURCE_DIR}")
add_dependencies(krcell_io_tests krcell_plugin_sim krcell_plugin_digin krcell_plugin_analog
                 krcell_plugin_test_lossy krcell_plugin_test_badabi krcell_plugin_test_noabi)
# The demo cell (SimPlugin.DemoCellRuns) names the vision plugin too.
if(TARGET krcell_plugin_vision)
  add_dependencies(krcell_io_tests krcell_plugin_vision)
else()
  target_compile_definitions(krcell_io_tests PRIVATE KRCELL_IO_NO_VISION=1)
endif()
gtest_discover_tests(krcell_io_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "io")

# The tick path allocates nothing (replaces global operator new: its own binary; not with the
# sanitizers, whose allocator interposes operator new itself).
if(NOT KRCELL_SANITIZE)
  add_executable(krcell_io_rt_tests test_realtime.cpp)
  target_link_libraries(krcell_io_rt_tests PRIVATE krcell_io GTest::gtest_main krcell_warnings)
  # g++ 12 flags free() in the replacement operator delete (it pairs it with the builtin new).
  target_compile_options(krcell_io_rt_tests PRIVATE -Wno-mismatched-new-delete)
  target_compile_definitions(krcell_io_rt_tests PRIVATE
    KRCELL_IO_TEST_PLUGIN_DIR="${KRCELL_IO_TEST_PLUGIN_DIR}")
  add_dependencies(krcell_io_rt_tests krcell_plugin_sim krcell_plugin_digin)
  gtest_discover_tests(krcell_io_rt_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "io")
endif()
