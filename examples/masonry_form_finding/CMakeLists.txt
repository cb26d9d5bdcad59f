# A user's project: copy this folder, then
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<pdm prefix> && cmake --build build && build/masonry_form_finding OUT.off
cmake_minimum_required(VERSION 3.25)
project(pdm_example_masonry_form_finding LANGUAGES CXX)
if(NOT TARGET pdm::masonry)
  find_package(pdm REQUIRED)
endif()
add_executable(masonry_form_finding main.cpp)
target_link_libraries(masonry_form_finding PRIVATE pdm::masonry)  # pdm + Ceres + IPOPT (include/pdm/masonry/)
