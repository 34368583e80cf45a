# DDS tests. Integration tests start the fake cell and probes as separate processes; each test
# uses its own DDS domain and localhost unicast discovery, so parallel ctest runs do not meet.
if(NOT TARGET krcell_dds)
  return()
endif()
# Fast DDS 2.9 (Debian) deletes its StatisticsReaderImpl through a base pointer of another size,
# which AddressSanitizer reports as new-delete-type-mismatch inside libfastrtps; not ours.
set(_dds_test_env "ASAN_OPTIONS=new_delete_type_mismatch=0")

add_executable(dds_fake_cell fake_cell.cpp)
target_link_libraries(dds_fake_cell PRIVATE krcell_dds krcell_warnings)
add_executable(dds_probe dds_probe.cpp)
target_link_libraries(dds_probe PRIVATE krcell_dds krcell_warnings)
add_executable(dds_monitor dds_monitor.cpp)
target_link_libraries(dds_monitor PRIVATE krcell_dds krcell_warnings)

add_executable(dds_unit_test dds_unit_test.cpp)
find_package(yaml-cpp REQUIRED)
target_link_libraries(dds_unit_test PRIVATE krcell_dds yaml-cpp GTest::gtest_main krcell_warnings)
target_compile_definitions(dds_unit_test PRIVATE KRCELL_SOURCE_DIR="${KRCELL_SOURCE_DIR}")
gtest_discover_tests(dds_unit_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS dds ENVIRONMENT ${_dds_test_env})

find_program(FAST_DISCOVERY_SERVER fast-discovery-server)
add_executable(dds_cell_test dds_cell_test.cpp)
target_link_libraries(dds_cell_test PRIVATE krcell_dds GTest::gtest_main krcell_warnings)
target_compile_definitions(dds_cell_test PRIVATE
  FAKE_CELL="$<TARGET_FILE:dds_fake_cell>"
  DDS_PROBE="$<TARGET_FILE:dds_probe>"
  DDS_MONITOR="$<TARGET_FILE:dds_monitor>"
  FAST_DISCOVERY_SERVER="${FAST_DISCOVERY_SERVER}"
  QOS_XML="${KRCELL_SOURCE_DIR}/configs/dds/krcell-qos.xml")
add_dependencies(dds_cell_test dds_fake_cell dds_probe dds_monitor)
gtest_discover_tests(dds_cell_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS dds TIMEOUT 60 ENVIRONMENT ${_dds_test_env})

add_executable(dds_rt_test dds_rt_test.cpp)
target_link_libraries(dds_rt_test PRIVATE krcell_dds GTest::gtest_main ${CMAKE_DL_LIBS}
                                  krcell_warnings)
gtest_discover_tests(dds_rt_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS dds TIMEOUT 60 ENVIRONMENT ${_dds_test_env})

# The real `krcell serve` as a separate process on the test cell of tests/dds/cells/.
find_package(yaml-cpp REQUIRED)
add_executable(dds_serve_test dds_serve_test.cpp)
target_link_libraries(dds_serve_test PRIVATE krcell_dds yaml-cpp GTest::gtest_main krcell_warnings)
target_compile_definitions(dds_serve_test PRIVATE
  KRCELL_BIN="$<TARGET_FILE:krcell>"
  KRCELL_VISION_BIN="$<$<TARGET_EXISTS:krcell-vision>:$<TARGET_FILE:krcell-vision>>"
  DDS_PROBE="$<TARGET_FILE:dds_probe>"
  CELLS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/cells"
  KRL_SYSTEM_DIR="${KRCELL_SOURCE_DIR}/controller/krl-system")
add_dependencies(dds_serve_test krcell dds_probe)
if(TARGET krcell-vision)
  add_dependencies(dds_serve_test krcell-vision)
endif()
if(TARGET krcell_plugin_sim)
  add_dependencies(dds_serve_test krcell_plugin_sim)
endif()
gtest_discover_tests(dds_serve_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS dds TIMEOUT 90 ENVIRONMENT ${_dds_test_env})
