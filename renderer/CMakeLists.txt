# Two libraries: lt_scene, the scene and the CPU reference DRR (no GL, no image I/O: what a
# headless tool or test needs), and lt_renderer, the GL context, wrappers and GL DRR passes.
file(GLOB LT_RENDERER_GL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gl_*.cpp)
file(GLOB LT_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(LT_RENDERER_GL_SOURCES)
  list(REMOVE_ITEM LT_SCENE_SOURCES ${LT_RENDERER_GL_SOURCES})
endif()
add_library(lt_scene STATIC ${LT_SCENE_SOURCES})
target_link_libraries(lt_scene PUBLIC lt_core)

add_library(lt_renderer STATIC ${LT_RENDERER_GL_SOURCES})
target_link_libraries(lt_renderer PUBLIC lt_core lt_scene lt_shaders OpenGL::OpenGL OpenGL::EGL glfw)
