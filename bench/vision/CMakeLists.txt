# Vision benchmarks (Google Benchmark): detection + pose vs plain apriltag, calibration from 20
# images, tracking latency per 1280x960 frame.
if(NOT TARGET krcell_vision)
  return()
endif()
add_executable(bench_vision bench_vision.cpp)
target_link_libraries(bench_vision PRIVATE krcell_vision krcell_plugin_vision_static yaml-cpp
                      benchmark::benchmark krcell_warnings)
target_compile_definitions(bench_vision PRIVATE
  KRCELL_KRL_SYSTEM_DIR="${KRCELL_SOURCE_DIR}/controller/krl-system")
