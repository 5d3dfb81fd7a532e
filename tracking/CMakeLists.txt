# Two libraries: lt_tracking, the tracker, the CPU reference backend and its operations (no GL),
# and lt_tracking_gl, the GL backend's passes and the backend factory (which makes either).
file(GLOB LT_TRACKING_GL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gl_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/backend_factory.cpp)
file(GLOB LT_TRACKING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM LT_TRACKING_SOURCES ${LT_TRACKING_GL_SOURCES})
add_library(lt_tracking STATIC ${LT_TRACKING_SOURCES})
target_link_libraries(lt_tracking PUBLIC lt_core lt_scene ${OpenCV_LIBS})
target_include_directories(lt_tracking PUBLIC ${OpenCV_INCLUDE_DIRS})

add_library(lt_tracking_gl STATIC ${LT_TRACKING_GL_SOURCES})
target_link_libraries(lt_tracking_gl PUBLIC lt_tracking lt_renderer)
