# libFuzzer targets, one per parser: fuzz/<name>.cpp -> fuzz_<name> (scripts/fuzz runs them).
# Coverage feedback: the code that parses is compiled with -fsanitize=fuzzer-no-link (the rest of
# the build is not, so the sanitized test suite in the same build folder stays fast).
set(LT_FUZZ_COVERAGE -fsanitize=fuzzer-no-link)
target_compile_options(lt_core PRIVATE ${LT_FUZZ_COVERAGE})
target_compile_options(lt_io PRIVATE ${LT_FUZZ_COVERAGE})
# The workstation's two readers are compiled into their targets (instrumented there) so those
# targets need only lt_io, not the whole application.
set(LT_FUZZ_EXTRA_track_csv ${LT_ROOT}/app/track_csv.cpp)
set(LT_FUZZ_LIBS_track_csv lt_tracking)  # track_csv.cpp scores with tracking/metrics
set(LT_FUZZ_EXTRA_annotations ${LT_ROOT}/app/annotations.cpp)

add_library(lt_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(lt_fuzz_support PUBLIC lt_io nlohmann_json::nlohmann_json)
target_include_directories(lt_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(lt_fuzz_support PRIVATE LT_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM fuzz_srcs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_support.cpp)
foreach(src ${fuzz_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(fuzz_${name} ${src} ${LT_FUZZ_EXTRA_${name}})
  target_compile_options(fuzz_${name} PRIVATE ${LT_FUZZ_COVERAGE})
  target_link_libraries(fuzz_${name} PRIVATE lt_fuzz_support ${LT_FUZZ_LIBS_${name}})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND LT_FUZZ_TARGETS fuzz_${name})
endforeach()
add_custom_target(fuzzers DEPENDS ${LT_FUZZ_TARGETS})
