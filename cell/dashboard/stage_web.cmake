# Copies the dashboard page and the vendor ES modules it imports into the web root.
# cmake -DSRC=<web sources> -DNODE_MODULES=<node_modules> -DDEST=<web root> -P stage_web.cmake
foreach(v SRC NODE_MODULES DEST)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "stage_web.cmake: -D${v}=... missing")
  endif()
endforeach()
file(MAKE_DIRECTORY ${DEST}/vendor/addons/controls)
file(GLOB _files ${SRC}/*.html ${SRC}/*.js ${SRC}/*.css)
file(COPY ${_files} DESTINATION ${DEST})
set(_vendor
    three/build/three.module.js:vendor/three.module.js
    three/build/three.core.js:vendor/three.core.js
    three/examples/jsm/controls/OrbitControls.js:vendor/addons/controls/OrbitControls.js
    three/LICENSE:vendor/three.LICENSE)
foreach(pair ${_vendor})
  string(REPLACE ":" ";" parts ${pair})
  list(GET parts 0 from)
  list(GET parts 1 to)
  if(NOT EXISTS ${NODE_MODULES}/${from})
    message(FATAL_ERROR "stage_web.cmake: ${NODE_MODULES}/${from} missing (did npm ci run?)")
  endif()
  configure_file(${NODE_MODULES}/${from} ${DEST}/${to} COPYONLY)
endforeach()
