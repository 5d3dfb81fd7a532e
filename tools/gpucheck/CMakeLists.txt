# lungtrack-gpucheck: the self-contained GPU check (scripts/gpu-bundle). It links the GL passes,
# the CPU reference DRR/NCC and the phantom, nothing that needs image I/O, OpenCV or GLFW:
# --as-needed drops the shared libraries the static ones list but this program never calls
# (scripts/gpu-bundle checks with readelf that only libc/libm and the GL/EGL loaders remain),
# the C++ runtime is linked statically and libgcc_s (always present) dynamically, so the bundle needs
# glibc >= 2.34 only (glibc_compat.c).
add_executable(lungtrack-gpucheck main.cpp check_report.cpp glibc_compat.c ${LT_ROOT}/app/bench/stats.cpp)
target_link_libraries(lungtrack-gpucheck PRIVATE lt_tracking_gl lt_sim)
target_link_options(lungtrack-gpucheck PRIVATE -Wl,--as-needed -static-libstdc++)
