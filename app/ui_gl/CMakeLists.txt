# The UI core's OpenGL 4.5 backend: draws lt_ui's command lists with the renderer's GL wrappers.
file(GLOB LT_UI_GL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lt_ui_gl STATIC ${LT_UI_GL_SOURCES})
target_link_libraries(lt_ui_gl PUBLIC lt_ui lt_renderer)
