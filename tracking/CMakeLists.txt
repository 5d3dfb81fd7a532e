file(GLOB LT_TRACKING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lt_tracking STATIC ${LT_TRACKING_SOURCES})
target_link_libraries(lt_tracking PUBLIC lt_core lt_io lt_renderer ${OpenCV_LIBS})
target_include_directories(lt_tracking PUBLIC ${OpenCV_INCLUDE_DIRS})
