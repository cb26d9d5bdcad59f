# A user's project: copy this folder, then
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<pdm prefix> && cmake --build build && build/metric_round_trip MESH
cmake_minimum_required(VERSION 3.25)
project(pdm_example_metric_round_trip LANGUAGES CXX)
if(NOT TARGET pdm::metric)
  find_package(pdm REQUIRED)
endif()
add_executable(metric_round_trip main.cpp)
target_link_libraries(metric_round_trip PRIVATE pdm::metric)  # pdm + Ceres (include/pdm/metric/)
