# krcell_motion: frames, robot models, kinematics, motion profiles, path geometry, and the
# advance-run planner / main-run interpolator (main_run.h).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)

add_library(krcell_motion STATIC
  blend.cpp
  block_profile.cpp
  correction.cpp
  follower.cpp
  frame.cpp
  kinematics.cpp
  main_run.cpp
  path.cpp
  profile.cpp
  ptp.cpp
  robot_model.cpp
)
target_include_directories(krcell_motion PUBLIC ${KRCELL_SOURCE_DIR}/controller)
target_link_libraries(krcell_motion PUBLIC Eigen3::Eigen PRIVATE yaml-cpp krcell_warnings)
