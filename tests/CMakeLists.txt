# One GoogleTest executable per area: tests/<area>/*.cpp -> test_<area>.
# Tests may run the built program (LT_BINARY) and write under the build tree (LT_TEST_TMP).
find_package(GTest REQUIRED)
include(GoogleTest)

set(LT_TEST_TMP ${CMAKE_BINARY_DIR}/test-tmp)
file(MAKE_DIRECTORY ${LT_TEST_TMP})

# tests/support/*.cpp: helpers every area may use (scratch folders, fixtures such as DICOM files).
file(GLOB support_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
foreach(area core io renderer sim tracking gl app numerics)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(srcs)
    add_executable(test_${area} ${srcs} ${support_srcs})
    target_link_libraries(test_${area} PRIVATE lt_app GTest::gtest_main)
    target_include_directories(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(test_${area} PRIVATE
      LT_BINARY="$<TARGET_FILE:lungtrack>" LT_TEST_TMP="${LT_TEST_TMP}" LT_SOURCE_DIR="${LT_ROOT}")
    add_dependencies(test_${area} lungtrack)
    gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900)
  endif()
endforeach()
