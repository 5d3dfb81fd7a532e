# The immediate-mode UI core: widgets, layout, the command list, the bitmap font and PNG
# output. No GL and no window here (backends depend on the core, never the reverse).
file(GLOB LT_UI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lt_ui STATIC ${LT_UI_SOURCES})
target_link_libraries(lt_ui PUBLIC lt_core PRIVATE ZLIB::ZLIB)
