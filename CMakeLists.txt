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

find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(glm REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
# Debian's OpenImageIO CMake config references tools we do not install; pkg-config is enough.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(OPENEXR REQUIRED IMPORTED_TARGET OpenEXR)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 3.3 REQUIRED)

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

enable_testing()
add_subdirectory(tests)
