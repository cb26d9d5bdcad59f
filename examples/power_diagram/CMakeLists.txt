# A user's project: copy this folder, then
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<pdm prefix> && cmake --build build && build/power_diagram
cmake_minimum_required(VERSION 3.25)
project(pdm_example_power_diagram LANGUAGES CXX)
if(NOT TARGET pdm::pdm)
  find_package(pdm REQUIRED)
endif()
add_executable(power_diagram main.cpp)
target_link_libraries(power_diagram PRIVATE pdm::pdm)
