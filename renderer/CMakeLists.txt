file(GLOB LT_RENDERER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lt_renderer STATIC ${LT_RENDERER_SOURCES})
target_link_libraries(lt_renderer PUBLIC lt_core lt_io lt_shaders OpenGL::OpenGL OpenGL::EGL glfw)
