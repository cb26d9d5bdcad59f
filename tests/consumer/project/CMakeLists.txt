cmake_minimum_required(VERSION 3.25)
project(pdm_consumer LANGUAGES CXX)
find_package(pdm REQUIRED)
# The README snippet two ways: header-only (pdm::pdm: every template compiled
# here, CGAL parsed) and against the compiled instances (pdm::instances:
# pdm/pdm.hpp then declares PowerDiagram<3> only).
add_executable(app main.cpp)
target_link_libraries(app PRIVATE pdm::pdm)
add_executable(app_instances main.cpp no_cgal.cpp)
target_link_libraries(app_instances PRIVATE pdm::instances)
