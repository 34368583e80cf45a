# DDS types of the cell, generated from IDL with fastddsgen at build time into the build tree.
# Target: krcell_idl (static library with the generated types and their PubSubTypes).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(_idl_files krcell ros2_mirrors)
set(_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${_gen_dir})
set(_gen_sources)
foreach(_idl ${_idl_files})
  set(_out ${_gen_dir}/${_idl}.cxx ${_gen_dir}/${_idl}.h ${_gen_dir}/${_idl}PubSubTypes.cxx
           ${_gen_dir}/${_idl}PubSubTypes.h)
  add_custom_command(
    OUTPUT ${_out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen_dir}
    COMMAND ${FASTDDSGEN} -replace -d ${_gen_dir} ${CMAKE_CURRENT_SOURCE_DIR}/${_idl}.idl
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_idl}.idl
    WORKING_DIRECTORY ${_gen_dir}
    COMMENT "fastddsgen ${_idl}.idl"
    VERBATIM)
  list(APPEND _gen_sources ${_gen_dir}/${_idl}.cxx ${_gen_dir}/${_idl}PubSubTypes.cxx)
endforeach()

# Generated code is not held to the project's warning flags (krcell_warnings is not linked).
add_library(krcell_idl STATIC ${_gen_sources})
target_include_directories(krcell_idl PUBLIC ${_gen_dir})
target_link_libraries(krcell_idl PUBLIC fastrtps fastcdr)
target_compile_options(krcell_idl PRIVATE -w)
