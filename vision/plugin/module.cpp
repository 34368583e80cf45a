// Exports the vision plugin from krcell_plugin_vision.so.
#include "vision/plugin/vision_plugin.h"

KRCELL_IO_PLUGIN_FACTORY(krcell::vision::create_vision_plugin().release())
