# The command-line program and the workstation. Library code lives in lt_app so tests
# can drive commands in-process; main.cpp is the only place that turns errors into exit codes.
# The UI core (ui/, no GL) and its GL backend (ui_gl/) are libraries of their own.
add_subdirectory(ui)
add_subdirectory(ui_gl)
file(GLOB LT_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
list(REMOVE_ITEM LT_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(lt_app STATIC ${LT_APP_SOURCES})
target_link_libraries(lt_app PUBLIC lt_core lt_io lt_renderer lt_sim lt_tracking lt_ui lt_ui_gl nlohmann_json::nlohmann_json ZLIB::ZLIB)
target_compile_definitions(lt_app PUBLIC LT_VERSION="${PROJECT_VERSION}" LT_ASSETS_DIR="${LT_ROOT}/assets")

add_executable(lungtrack main.cpp)
target_link_libraries(lungtrack PRIVATE lt_app)
