# A user's project: copy this folder, then
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<pdm prefix> && cmake --build build && build/your_own_complex
cmake_minimum_required(VERSION 3.25)
project(pdm_example_your_own_complex LANGUAGES CXX)
if(NOT TARGET pdm::pdm)
  find_package(pdm REQUIRED)
endif()
add_executable(your_own_complex main.cpp)
target_link_libraries(your_own_complex PRIVATE pdm::pdm)
