# Dashboard benchmarks (docs/dashboard.md): load of 20 pages at 83 Hz state, model fan-out.
if(NOT TARGET krcell_dashboard OR NOT TARGET krcell_dashboard_feeder)
  return()
endif()
add_executable(krcell_dashboard_bench dashboard_bench.cpp)
target_link_libraries(krcell_dashboard_bench PRIVATE krcell_dashboard benchmark::benchmark
                                                     krcell_warnings)
target_compile_definitions(krcell_dashboard_bench PRIVATE
                           KRCELL_FEEDER="$<TARGET_FILE:krcell_dashboard_feeder>"
                           KRCELL_WEB_ROOT="${KRCELL_DASHBOARD_WEB_ROOT}")
add_dependencies(krcell_dashboard_bench krcell_dashboard_feeder)
if(TARGET krcell_dashboard_dds_feeder AND TARGET krcell_dashboard_bin)
  target_compile_definitions(krcell_dashboard_bench PRIVATE
                             KRCELL_DDS_FEEDER="$<TARGET_FILE:krcell_dashboard_dds_feeder>"
                             KRCELL_DASHBOARD_BIN="$<TARGET_FILE:krcell_dashboard_bin>")
  add_dependencies(krcell_dashboard_bench krcell_dashboard_dds_feeder krcell_dashboard_bin)
endif()
if(TARGET krcell AND KRCELL_DASHBOARD_WITH_DDS)
  # BM_Load_Serve: the real cell (`krcell serve`) and the real `krcell dashboard`.
  target_compile_definitions(krcell_dashboard_bench PRIVATE KRCELL_BIN="$<TARGET_FILE:krcell>"
                             KRCELL_TEST_CELL_DIR="${KRCELL_SOURCE_DIR}/tests/dashboard/cell")
  add_dependencies(krcell_dashboard_bench krcell)
endif()
