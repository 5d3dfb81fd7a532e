file(GLOB LT_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lt_io STATIC ${LT_IO_SOURCES})
target_link_libraries(lt_io PUBLIC lt_core PRIVATE ZLIB::ZLIB PkgConfig::OIIO PkgConfig::OPENEXR nlohmann_json::nlohmann_json
  DCMTK::dcmdata DCMTK::dcmjpeg DCMTK::dcmjpls DCMTK::oflog DCMTK::ofstd)
