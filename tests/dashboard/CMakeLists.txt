# Dashboard tests (docs/dashboard.md): unit tests of the model, the JSON reader and the server,
# and the end-to-end browser test (headless Chromium driven by playwright-core).
if(NOT TARGET krcell_dashboard)
  return()
endif()

add_executable(krcell_dashboard_feeder feeder.cpp)
target_include_directories(krcell_dashboard_feeder PRIVATE ${KRCELL_SOURCE_DIR}/controller)
target_link_libraries(krcell_dashboard_feeder PRIVATE krcell_dashboard krcell_warnings)

add_executable(krcell_dashboard_bin dashboard_bin.cpp)
target_link_libraries(krcell_dashboard_bin PRIVATE krcell_dashboard krcell_warnings)

if(KRCELL_DASHBOARD_WITH_DDS)
  add_executable(krcell_dashboard_dds_feeder dds_feeder.cpp)
  target_link_libraries(krcell_dashboard_dds_feeder PRIVATE krcell_dds krcell_warnings)
  # Reads a cell's message window over DDS for the test against the real cell (e2e_serve.mjs).
  add_executable(krcell_dashboard_probe probe.cpp)
  target_link_libraries(krcell_dashboard_probe PRIVATE krcell_dds krcell_warnings)
endif()

add_executable(dashboard_tests model_test.cpp server_test.cpp)
target_link_libraries(dashboard_tests PRIVATE krcell_dashboard GTest::gtest_main krcell_warnings)
gtest_discover_tests(dashboard_tests TEST_PREFIX "dashboard/" DISCOVERY_MODE PRE_TEST)

if(KRCELL_DASHBOARD_WITH_DDS)
  add_executable(dashboard_dds_tests dds_source_test.cpp)
  target_link_libraries(dashboard_dds_tests PRIVATE krcell_dashboard krcell_dds GTest::gtest_main
                                                    krcell_warnings)
  # Debian's Fast DDS 2.9 deletes its readers with a mismatched size (inside libfastrtps):
  # ignored in the sanitizer build, as in tests/dds.
  gtest_discover_tests(dashboard_dds_tests TEST_PREFIX "dashboard/" DISCOVERY_MODE PRE_TEST
                       PROPERTIES ENVIRONMENT "ASAN_OPTIONS=new_delete_type_mismatch=0")
endif()

# The page's own logic (kinematics, FOLD parsing) under node's test runner.
find_program(NODE_PROGRAM node)
if(NODE_PROGRAM)
  add_test(NAME dashboard/web-unit
           COMMAND ${NODE_PROGRAM} --test ${CMAKE_CURRENT_SOURCE_DIR}/web_unit.test.mjs)
endif()

# End to end in a real browser. Needs Debian's chromium and the npm packages of
# cell/dashboard/web (installed by the krcell_dashboard_web target from the lockfile).
set(KRCELL_CHROMIUM /usr/bin/chromium CACHE FILEPATH "Chromium for the dashboard browser test")
if(NODE_PROGRAM AND TARGET krcell_dashboard_web AND EXISTS ${KRCELL_CHROMIUM})
  add_test(NAME dashboard/e2e-browser
           COMMAND ${NODE_PROGRAM} ${CMAKE_CURRENT_SOURCE_DIR}/e2e.mjs
                   --feeder $<TARGET_FILE:krcell_dashboard_feeder>
                   --web-root ${KRCELL_DASHBOARD_WEB_ROOT}
                   --node-modules ${KRCELL_DASHBOARD_NODE_MODULES}
                   --chromium ${KRCELL_CHROMIUM}
                   --artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  set_tests_properties(dashboard/e2e-browser PROPERTIES TIMEOUT 120)
  add_test(NAME dashboard/e2e-browser-readonly
           COMMAND ${NODE_PROGRAM} ${CMAKE_CURRENT_SOURCE_DIR}/e2e.mjs --read-only
                   --feeder $<TARGET_FILE:krcell_dashboard_feeder>
                   --web-root ${KRCELL_DASHBOARD_WEB_ROOT}
                   --node-modules ${KRCELL_DASHBOARD_NODE_MODULES}
                   --chromium ${KRCELL_CHROMIUM}
                   --artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts-readonly)
  set_tests_properties(dashboard/e2e-browser-readonly PROPERTIES TIMEOUT 120)
  if(KRCELL_DASHBOARD_WITH_DDS)
    # The same checks with the real dashboard process reading a simulated cell over DDS
    # (the cell side is the real bridge of cell/dds).
    add_test(NAME dashboard/e2e-browser-dds
             COMMAND ${NODE_PROGRAM} ${CMAKE_CURRENT_SOURCE_DIR}/e2e.mjs
                     --dashboard $<TARGET_FILE:krcell_dashboard_bin>
                     --dds-feeder $<TARGET_FILE:krcell_dashboard_dds_feeder>
                     --program-file ${CMAKE_CURRENT_SOURCE_DIR}/programs/DEMO.src
                     --web-root ${KRCELL_DASHBOARD_WEB_ROOT}
                     --node-modules ${KRCELL_DASHBOARD_NODE_MODULES}
                     --chromium ${KRCELL_CHROMIUM}
                     --artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts-dds)
    set_tests_properties(dashboard/e2e-browser-dds PROPERTIES TIMEOUT 180 ENVIRONMENT
                         "ASAN_OPTIONS=new_delete_type_mismatch=0")
    # The real cell (`krcell serve`, real time, KRL program tests/dashboard/cell) and the real
    # `krcell dashboard` process over DDS, with a probe subscriber checking the cell's side.
    if(TARGET krcell)
      add_test(NAME dashboard/e2e-browser-serve
               COMMAND ${NODE_PROGRAM} ${CMAKE_CURRENT_SOURCE_DIR}/e2e_serve.mjs
                       --krcell $<TARGET_FILE:krcell>
                       --probe $<TARGET_FILE:krcell_dashboard_probe>
                       --cell-dir ${CMAKE_CURRENT_SOURCE_DIR}/cell
                       --web-root ${KRCELL_DASHBOARD_WEB_ROOT}
                       --node-modules ${KRCELL_DASHBOARD_NODE_MODULES}
                       --chromium ${KRCELL_CHROMIUM}
                       --artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts-serve)
      set_tests_properties(dashboard/e2e-browser-serve PROPERTIES TIMEOUT 240 ENVIRONMENT
                           "ASAN_OPTIONS=new_delete_type_mismatch=0")
    endif()
  endif()
else()
  message(WARNING "dashboard: browser tests disabled (need node, npm and ${KRCELL_CHROMIUM}; apt-get install chromium)")
endif()
