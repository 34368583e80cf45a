# krcell_edit: the program tools of the external editor (`krcell edit`, docs/edit.md).
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
find_package(yaml-cpp REQUIRED)
add_library(krcell_edit STATIC
  commands.cpp
  errors.cpp
  geometry.cpp
  hotedit.cpp
  hotedit_online.cpp
  limits.cpp
  limits_recorder.cpp
  main.cpp
  program.cpp
  text.cpp)
target_include_directories(krcell_edit PUBLIC ${KRCELL_SOURCE_DIR}/cell PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(krcell_edit PUBLIC krcell_krl krcell_motion krcell_system krcell_vm
                      PRIVATE yaml-cpp krcell_warnings)
target_compile_definitions(krcell_edit PRIVATE
  KRCELL_EDIT_ROBOTS_DIR="${KRCELL_SOURCE_DIR}/configs/robots")
# `krcell edit hotedit` talks to a running cell over DDS when the DDS part is built.
if(TARGET krcell_dds)
  target_sources(krcell_edit PRIVATE hotedit_cli.cpp)
  target_link_libraries(krcell_edit PRIVATE krcell_dds)
  target_compile_definitions(krcell_edit PRIVATE KRCELL_EDIT_WITH_DDS=1)
endif()
