# A user's project: copy this folder, then
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<pdm prefix> && cmake --build build && build/your_own_density
cmake_minimum_required(VERSION 3.25)
project(pdm_example_your_own_density LANGUAGES CXX)
if(NOT TARGET pdm::pdm)
  find_package(pdm REQUIRED)
endif()
add_executable(your_own_density main.cpp)
target_link_libraries(your_own_density PRIVATE pdm::pdm)
