# The vision I/O plugin: tracked board offsets as $ANIN channels and the KRL function
# VISION_CALIB_BASE(n) (krcell_plugin_vision.so).
# krcell_plugin_vision_static links the same code into test binaries.
find_package(Threads REQUIRED)
add_library(krcell_plugin_vision_static STATIC vision_plugin.cpp calib_function.cpp)
target_link_libraries(krcell_plugin_vision_static PUBLIC krcell_vision krcell_io Threads::Threads
                      PRIVATE krcell_warnings)

krcell_add_plugin(vision SOURCES module.cpp LIBS krcell_plugin_vision_static)
