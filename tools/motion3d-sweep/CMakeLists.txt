# lungtrack-motion3d-sweep: the measurement harness behind docs/motion3d.md (run by hand).
add_executable(lungtrack-motion3d-sweep main.cpp)
target_link_libraries(lungtrack-motion3d-sweep PRIVATE lt_app)
