# The command-line program and the workstation. Library code lives in lt_app so tests
# can drive commands in-process; main.cpp is the only place that turns errors into exit codes.
# The UI core (ui/, no GL) and its GL backend (ui_gl/) are libraries of their own.
add_subdirectory(ui)
add_subdirectory(ui_gl)
file(GLOB LT_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/plot/*.cpp)
list(REMOVE_ITEM LT_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(lt_app STATIC ${LT_APP_SOURCES})
target_link_libraries(lt_app PUBLIC lt_core lt_io lt_renderer lt_sim lt_tracking lt_tracking_gl lt_ui lt_ui_gl nlohmann_json::nlohmann_json ZLIB::ZLIB
  PkgConfig::CAIRO)
target_compile_definitions(lt_app PUBLIC LT_VERSION="${PROJECT_VERSION}")

add_executable(lungtrack main.cpp)
target_link_libraries(lungtrack PRIVATE lt_app)

# Installed like a tool: the program (shaders and the UI font are compiled in; nothing is read
# from the source tree at run time) and its man page, made from the same text as `lungtrack help`.
include(GNUInstallDirs)
install(TARGETS lungtrack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/lungtrack.1
  COMMAND lungtrack help --man ${CMAKE_CURRENT_BINARY_DIR}/lungtrack.1
  DEPENDS lungtrack COMMENT "lungtrack.1 from lungtrack help --man" VERBATIM)
add_custom_target(lungtrack_man ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/lungtrack.1)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lungtrack.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
