# A user's project: copy this folder, then
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<pdm prefix> && cmake --build build && build/fluid_from_cpp
cmake_minimum_required(VERSION 3.25)
project(pdm_example_fluid_from_cpp LANGUAGES CXX)
if(NOT TARGET pdm::pdm)
  find_package(pdm REQUIRED)
endif()
add_executable(fluid_from_cpp main.cpp)
target_link_libraries(fluid_from_cpp PRIVATE pdm::pdm)
