# krcell_vision: AprilTag detection, tag/board pose, camera and hand-eye calibration, base
# calibration and tracking (issue 8). Added by the top level only when KRCELL_WITH_VISION is ON.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco videoio)
find_package(apriltag REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)

add_library(krcell_vision STATIC
  error.cpp
  camera.cpp
  detector.cpp
  pose.cpp
  board.cpp
  base_calibration.cpp
  camera_calibration.cpp
  handeye.cpp
  tracker.cpp
  annotate.cpp
  config.cpp
  config_dat.cpp
  source.cpp
  calibration_service.cpp
  cli.cpp
  synth/render.cpp  # synthetic renderer: tests, benchmarks, `krcell-vision render`
  synth/drift.cpp   # drifting-workpiece sequence with ground truth
  synth/demo_cell.cpp  # the demo cell's recorded calibration images
)
target_include_directories(krcell_vision PUBLIC ${KRCELL_SOURCE_DIR})
target_link_libraries(krcell_vision
  PUBLIC krcell_motion krcell_system krcell_vm Eigen3::Eigen ${OpenCV_LIBS} apriltag::apriltag
  PRIVATE apriltag::apriltag-utils yaml-cpp CLI11::CLI11 krcell_warnings)
target_include_directories(krcell_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# Standalone driver for the CLI entry points (the lead wires them into `krcell`).
add_executable(krcell-vision main.cpp)
target_link_libraries(krcell-vision PRIVATE krcell_vision krcell_warnings)

# The I/O plugin adapter (krcell_plugin_vision.so).
add_subdirectory(plugin)
