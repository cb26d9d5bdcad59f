find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per include/pdm/ folder: tests/<folder>/*.cpp.
# Fewer, larger executables keep CGAL's compile time in check; a shared
# precompiled header carries CGAL, Eigen and TBB.
add_library(pdm_test_pch OBJECT pch_anchor.cpp)
target_link_libraries(pdm_test_pch PUBLIC pdm::instances pdm_warnings GTest::gtest)
target_precompile_headers(pdm_test_pch PUBLIC pch.hpp)

function(pdm_add_test_folder folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(target test_${folder})
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE pdm::instances pdm_warnings GTest::gtest_main ${ARGN})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_precompile_headers(${target} REUSE_FROM pdm_test_pch)
  target_compile_definitions(${target} PRIVATE PDM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             PDM_TOOL="$<TARGET_FILE_DIR:pdm_tool>/pdm")
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

foreach(folder core power operators solvers density sampling surface io)
  pdm_add_test_folder(${folder})
endforeach()
pdm_add_test_folder(fluid)
pdm_add_test_folder(masonry pdm::masonry)
pdm_add_test_folder(metric pdm::metric)
# tests/io runs the pdm tool (PDM_TOOL): build it with the tests.
if(TARGET test_io AND TARGET pdm_tool)
  add_dependencies(test_io pdm_tool)
endif()
pdm_add_test_folder(meshing pdm::metric)
if(TARGET test_meshing AND TARGET pdm_tool)
  add_dependencies(test_meshing pdm_tool)
endif()
# tests/io reads back the tool's VTK XML files with expat (a conforming XML parser).
find_package(EXPAT REQUIRED)
if(TARGET test_io)
  target_link_libraries(test_io PRIVATE EXPAT::EXPAT)
endif()
if(TARGET test_masonry AND TARGET pdm_tool)
  add_dependencies(test_masonry pdm_tool)
endif()
if(TARGET test_metric AND TARGET pdm_tool)
  add_dependencies(test_metric pdm_tool)
endif()

add_subdirectory(consumer)

# Every example runs and checks its own result (its exit status).
set(example_args_capacity_on_a_surface ${CMAKE_CURRENT_BINARY_DIR}/example-data/data/meshes/elephant.off)
set(example_args_your_own_density ${CMAKE_CURRENT_BINARY_DIR}/your_own_density.svg)
set(example_args_metric_round_trip ${example_args_capacity_on_a_surface})
set(example_args_masonry_form_finding ${CMAKE_CURRENT_BINARY_DIR}/masonry_form_finding.off)
foreach(cgal_tarball /usr/share/doc/libcgal-dev/data.tar.gz /usr/share/doc/libcgal-demo/data.tar.gz)
  if(EXISTS ${cgal_tarball} AND NOT EXISTS ${example_args_capacity_on_a_surface})
    file(ARCHIVE_EXTRACT INPUT ${cgal_tarball} DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/example-data
         PATTERNS data/meshes/elephant.off)
  endif()
endforeach()
foreach(example ${PDM_EXAMPLES})
  add_test(NAME example_${example} COMMAND ${example} ${example_args_${example}})
endforeach()

add_test(NAME HeadersHaveIncludeGuards
         COMMAND ${CMAKE_COMMAND} -DPDM_SOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/header_guards.cmake)
