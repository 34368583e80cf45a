# The cell's DDS face (docs/dds.md). Target krcell_dds: the bridge (publisher thread, command
# queue), participant factory, QoS, the `dds:` config section, client helpers, and the CLI
# entries monitor_main (`krcell monitor`) and security_main (`krcell security init`).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)

add_library(krcell_dds STATIC
  bridge.cpp
  client.cpp
  config.cpp
  convert.cpp
  monitor.cpp
  participant.cpp
  qos.cpp
  security.cpp)
target_include_directories(krcell_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(krcell_dds PUBLIC krcell_idl fastrtps fastcdr Threads::Threads
                                 PRIVATE yaml-cpp krcell_warnings)
target_compile_definitions(krcell_dds PRIVATE KRCELL_VERSION="${PROJECT_VERSION}"
                           KRCELL_SOURCE_DIR="${KRCELL_SOURCE_DIR}")
