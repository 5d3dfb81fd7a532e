# lungtrack-long-functions: lists the functions longer than a limit (issue #10: about 80 lines in
# tracking/ and app/); tests/CMakeLists.txt runs it as the function_length test.
add_executable(lungtrack-long-functions main.cpp)
