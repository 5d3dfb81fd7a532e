# GLSL sources embedded into the binary at build time (see embed_shaders.cmake).
file(GLOB LT_SHADER_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.glsl)
set(LT_SHADERS_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${LT_SHADERS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${LT_SHADERS_CPP} -DSRC_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${LT_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding GLSL shaders")
add_library(lt_shaders STATIC ${LT_SHADERS_CPP})
target_include_directories(lt_shaders PUBLIC ${LT_ROOT})
