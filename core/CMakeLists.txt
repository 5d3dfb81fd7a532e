add_library(lt_core STATIC
  errors.cpp
  geometry.cpp
  atomic_file.cpp
  sha256.cpp
  printable.cpp
  memory_budget.cpp
  rigid_pose.cpp
  huge_pages.cpp
)
target_include_directories(lt_core PUBLIC ${LT_ROOT})
target_link_libraries(lt_core PUBLIC glm::glm Threads::Threads)
