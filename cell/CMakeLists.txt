# The krcell program and its parts: the DDS types (idl/) and bridge (dds/), the dashboard, the
# editor tools (edit/), and the CLI (cli/), which links whichever of them are built.
# A part is picked up when its folder has a CMakeLists.txt.
macro(krcell_cell_part dir)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endmacro()

if(KRCELL_WITH_DDS)
  krcell_cell_part(idl)
  krcell_cell_part(dds)
  krcell_cell_part(dashboard)
endif()
krcell_cell_part(edit)
add_subdirectory(cli)
