file(GLOB LT_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lt_sim STATIC ${LT_SIM_SOURCES})
target_link_libraries(lt_sim PUBLIC lt_core lt_io lt_renderer)
