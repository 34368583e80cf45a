# krcell_edit: the program tools of the external editor (`krcell edit`, docs/edit.md).
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
add_library(krcell_edit STATIC
  commands.cpp
  errors.cpp
  geometry.cpp
  hotedit.cpp
  limits.cpp
  main.cpp
  program.cpp
  text.cpp)
target_include_directories(krcell_edit PUBLIC ${KRCELL_SOURCE_DIR}/cell PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(krcell_edit PUBLIC krcell_krl krcell_motion krcell_system
                      PRIVATE krcell_warnings)
target_compile_definitions(krcell_edit PRIVATE
  KRCELL_EDIT_ROBOTS_DIR="${KRCELL_SOURCE_DIR}/configs/robots")
