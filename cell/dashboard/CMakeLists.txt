# The monitoring dashboard (docs/dashboard.md): library krcell_dashboard with
# `int dashboard_main(int, char**)` for `krcell dashboard`, and the page staged into
# ${CMAKE_BINARY_DIR}/share/krcell/dashboard (target krcell_dashboard_web).
find_package(Boost 1.74 REQUIRED)  # Beast, Asio and Boost.System are header-only in 1.74
find_package(Threads REQUIRED)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

set(KRCELL_DASHBOARD_WEB_ROOT ${CMAKE_BINARY_DIR}/share/krcell/dashboard CACHE INTERNAL "")

add_library(krcell_dashboard STATIC model.cpp json_value.cpp server.cpp dashboard_main.cpp)
target_include_directories(krcell_dashboard PUBLIC ${KRCELL_SOURCE_DIR}/cell
                           PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(krcell_dashboard PUBLIC Boost::headers Threads::Threads
                      PRIVATE krcell_warnings)
target_compile_definitions(krcell_dashboard PRIVATE
                           KRCELL_DASHBOARD_WEB_ROOT="${KRCELL_DASHBOARD_WEB_ROOT}"
                           KRCELL_VERSION="${PROJECT_VERSION}")

# The DDS adapter needs the generated types of cell/idl (krcell_idl) and the participant and QoS
# helpers of cell/dds (krcell_dds), so that the dashboard joins the domain like every other tool.
target_include_directories(krcell_dashboard PRIVATE ${KRCELL_SOURCE_DIR}/controller)  # system/json.h
if(TARGET krcell_idl AND TARGET krcell_dds)
  target_sources(krcell_dashboard PRIVATE dds_source.cpp)
  target_link_libraries(krcell_dashboard PRIVATE krcell_idl krcell_dds)
  target_compile_definitions(krcell_dashboard PUBLIC KRCELL_DASHBOARD_WITH_DDS)
  set(KRCELL_DASHBOARD_WITH_DDS ON CACHE INTERNAL "")
else()
  message(STATUS "krcell dashboard: cell/idl or cell/dds (krcell_idl, krcell_dds) not available, DDS adapter left out")
  set(KRCELL_DASHBOARD_WITH_DDS OFF CACHE INTERNAL "")
endif()

# Front-end: `npm ci` from the committed lockfile into the build tree (once per lockfile change;
# nothing is fetched when node_modules is up to date), then the page and the vendor modules are
# copied into the web root. Without npm the page has no three.js: the target then fails loudly.
find_program(NPM_PROGRAM npm)
find_program(NODE_PROGRAM node)
set(_web_src ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(_npm_dir ${CMAKE_BINARY_DIR}/dashboard-npm)
set(KRCELL_DASHBOARD_NODE_MODULES ${_npm_dir}/node_modules CACHE INTERNAL "")
file(GLOB _web_files CONFIGURE_DEPENDS ${_web_src}/*.html ${_web_src}/*.js ${_web_src}/*.css)
if(NPM_PROGRAM)
  add_custom_command(
    OUTPUT ${_npm_dir}/npm-ci.stamp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_npm_dir}
    COMMAND ${CMAKE_COMMAND} -E copy ${_web_src}/package.json ${_web_src}/package-lock.json
            ${_npm_dir}/
    COMMAND ${CMAKE_COMMAND} -E chdir ${_npm_dir} ${NPM_PROGRAM} ci --no-audit --no-fund
            --prefer-offline --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E touch ${_npm_dir}/npm-ci.stamp
    DEPENDS ${_web_src}/package.json ${_web_src}/package-lock.json
    COMMENT "npm ci (dashboard front-end, from cell/dashboard/web/package-lock.json)"
    VERBATIM)
  add_custom_command(
    OUTPUT ${KRCELL_DASHBOARD_WEB_ROOT}/stage.stamp
    COMMAND ${CMAKE_COMMAND} -DSRC=${_web_src} -DNODE_MODULES=${_npm_dir}/node_modules
            -DDEST=${KRCELL_DASHBOARD_WEB_ROOT} -P ${CMAKE_CURRENT_SOURCE_DIR}/stage_web.cmake
    COMMAND ${CMAKE_COMMAND} -E touch ${KRCELL_DASHBOARD_WEB_ROOT}/stage.stamp
    DEPENDS ${_npm_dir}/npm-ci.stamp ${_web_files} ${CMAKE_CURRENT_SOURCE_DIR}/stage_web.cmake
    COMMENT "staging the dashboard page into ${KRCELL_DASHBOARD_WEB_ROOT}"
    VERBATIM)
  add_custom_target(krcell_dashboard_web ALL DEPENDS ${KRCELL_DASHBOARD_WEB_ROOT}/stage.stamp)
  add_dependencies(krcell_dashboard krcell_dashboard_web)
else()
  message(WARNING "krcell dashboard: npm not found; the page cannot be staged (apt-get install npm)")
endif()
