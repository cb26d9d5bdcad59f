# A user's project: copy this folder, then
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<pdm prefix> && cmake --build build && build/capacity_on_a_surface MESH
cmake_minimum_required(VERSION 3.25)
project(pdm_example_capacity_on_a_surface LANGUAGES CXX)
if(NOT TARGET pdm::pdm)
  find_package(pdm REQUIRED)
endif()
add_executable(capacity_on_a_surface main.cpp)
target_link_libraries(capacity_on_a_surface PRIVATE pdm::pdm)
