# lungtrack-track-debug: tracks a phantom folder and writes the images of chosen frames (run by hand).
add_executable(lungtrack-track-debug main.cpp)
target_link_libraries(lungtrack-track-debug PRIVATE lt_app)
