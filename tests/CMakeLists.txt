# One GoogleTest executable per area: tests/<area>/*.cpp -> test_<area>.
# Tests may run the built program (LT_BINARY) and write under the build tree (LT_TEST_TMP).
find_package(GTest REQUIRED)
include(GoogleTest)

set(LT_TEST_TMP ${CMAKE_BINARY_DIR}/test-tmp)
file(MAKE_DIRECTORY ${LT_TEST_TMP})

# Each area links the libraries it tests (the app area drives commands in-process: lt_app).
set(LT_TEST_LIBS_core lt_core lt_io)  # lt_io: fixtures for CLI runs
set(LT_TEST_LIBS_io lt_io lt_app)  # lt_app: the vendor tests convert scans with app/convert
set(LT_TEST_LIBS_renderer lt_scene lt_io)
set(LT_TEST_LIBS_sim lt_sim lt_scene lt_io)
set(LT_TEST_LIBS_tracking lt_tracking lt_io)
set(LT_TEST_LIBS_gl lt_tracking_gl lt_sim lt_io)
set(LT_TEST_LIBS_numerics lt_tracking_gl lt_io)
set(LT_TEST_LIBS_app lt_app)

# tests/support/*.cpp: helpers every area may use (scratch folders, fixtures such as DICOM files).
file(GLOB support_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
foreach(area core io renderer sim tracking gl app numerics)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(srcs)
    add_executable(test_${area} ${srcs} ${support_srcs})
    target_link_libraries(test_${area} PRIVATE ${LT_TEST_LIBS_${area}} GTest::gtest_main)
    target_include_directories(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(test_${area} PRIVATE
      LT_BINARY="$<TARGET_FILE:lungtrack>" LT_TEST_TMP="${LT_TEST_TMP}" LT_SOURCE_DIR="${LT_ROOT}")
    add_dependencies(test_${area} lungtrack)
    gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900 LABELS ${area})
  endif()
endforeach()

# The self-contained GPU check (scripts/gpu-bundle) built and run at its small size on llvmpipe.
add_test(NAME gpu_bundle_small
  COMMAND bash ${LT_ROOT}/tools/gpucheck/bundle_test.sh ${LT_ROOT} $<TARGET_FILE:lungtrack-gpucheck> ${LT_TEST_TMP}/gpu_bundle)
set_tests_properties(gpu_bundle_small PROPERTIES TIMEOUT 120)

# No function in tracking/ or app/ longer than about 80 lines (issue #10), by a brace-counting
# scan (tools/long-functions).
add_test(NAME function_length
  COMMAND lungtrack-long-functions --max-lines 80 --min-functions 500 ${LT_ROOT}/tracking ${LT_ROOT}/app)
set_tests_properties(function_length PROPERTIES TIMEOUT 60 LABELS core)

# The installed program on its own (cmake --install into a scratch prefix; tests/install_test.cmake).
add_test(NAME install_runs_from_another_folder
  COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DWORK=${LT_TEST_TMP}/install -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install_runs_from_another_folder PROPERTIES TIMEOUT 300)
