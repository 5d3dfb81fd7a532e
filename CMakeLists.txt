cmake_minimum_required(VERSION 3.22)
project(lungtrack VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Hardening builds (docs/robustness.md): scripts/run-sanitized-tests and scripts/fuzz use them.
option(LT_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LT_FUZZ "Build the libFuzzer targets of fuzz/ (clang only; implies LT_SANITIZE)" OFF)
if(LT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LT_FUZZ=ON needs clang (libFuzzer): configure with CC=clang CXX=clang++")
  endif()
  set(LT_SANITIZE ON CACHE BOOL "" FORCE)
endif()
if(LT_SANITIZE)
  # Line tables only: symbolized reports without the compile time of full debug info.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    add_compile_options(-gline-tables-only)
  else()
    add_compile_options(-g1)
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(glm REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
# Debian's OpenImageIO CMake config references tools we do not install; pkg-config is enough.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(OPENEXR REQUIRED IMPORTED_TARGET OpenEXR)
# The QA report (PDF and PNG from the same drawing code); fonts through fontconfig.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-pdf)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 3.3 REQUIRED)
# DICOM (io/dicom_*.cpp, io/rtstruct.cpp): Debian's libdcmtk-dev, linked PRIVATE to lt_io.
find_package(DCMTK CONFIG REQUIRED)

# Every library sees the repository root, so includes read "core/volume.h", "io/metaimage.h".
set(LT_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(core)
add_subdirectory(shaders)
add_subdirectory(io)
add_subdirectory(renderer)
add_subdirectory(sim)
add_subdirectory(tracking)
add_subdirectory(app)
add_subdirectory(tools/gpucheck)
add_subdirectory(tools/motion3d-sweep)
add_subdirectory(tools/long-functions)
add_subdirectory(tools/track-debug)

enable_testing()
add_subdirectory(tests)
if(LT_FUZZ)
  add_subdirectory(fuzz)
endif()

# A Debian package (scripts/make-deb): shared-library dependencies found by dpkg-shlibdeps, plus
# what is loaded at run time without being linked: the DejaVu fonts the report asks fontconfig
# for, and Mesa's EGL/GL drivers behind libglvnd.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME lungtrack)
set(CPACK_PACKAGE_VENDOR "lungtrack")
set(CPACK_PACKAGE_CONTACT "lungtrack maintainers <lungtrack@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Lung tumour tracking QA on CBCT projections (two-stage NCC, CPU and OpenGL)")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "fonts-dejavu-core, libegl-mesa0, libgl1-mesa-dri, libglx-mesa0")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "plastimatch, xvfb")
include(CPack)
