add_executable(krcell_motion_bench kinematics_bench.cpp main_run_bench.cpp)
target_link_libraries(krcell_motion_bench PRIVATE krcell_motion benchmark::benchmark krcell_warnings)
target_compile_definitions(krcell_motion_bench
                           PRIVATE KRCELL_ROBOTS_DIR="${KRCELL_SOURCE_DIR}/configs/robots")
