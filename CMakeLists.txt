cmake_minimum_required(VERSION 3.25)
project(pdm VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Geometric discretization with orthogonal primal-dual meshes")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(PDM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PDM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(PDM_BUILD_EXAMPLES "Build the examples and the pdm tool" ON)
option(PDM_WERROR "Treat warnings as errors in pdm's own code" ON)
set(PDM_SANITIZE "" CACHE STRING "Sanitizers for pdm's targets, e.g. address,undefined")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

# --- dependencies (Debian packages; see scripts/install-deps.sh) -------------
find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(PdmCholmod REQUIRED)
find_package(PdmStb REQUIRED)  # stb_image, for ImageDensity files
find_package(Ceres 2.1 REQUIRED)  # nonlinear problems: discrete metrics (Ch. 6), masonry shapes (Ch. 7)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET GLOBAL ipopt)  # the masonry stress QP (7.21)

# --- the library: header-only, one exported target ---------------------------
add_library(pdm INTERFACE)
add_library(pdm::pdm ALIAS pdm)
target_include_directories(pdm INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(pdm INTERFACE cxx_std_20)
target_link_libraries(pdm INTERFACE CGAL::CGAL Eigen3::Eigen TBB::tbb TBB::tbbmalloc Boost::boost pdm::cholmod pdm::stb)
target_compile_definitions(pdm INTERFACE CGAL_LINKED_WITH_TBB)
# Modules with dependencies of their own: pdm::metric (metric/, meshing/: Ceres)
# and pdm::masonry (masonry/: Ceres and IPOPT). The core needs neither.
add_library(pdm_metric INTERFACE)
add_library(pdm::metric ALIAS pdm_metric)
set_target_properties(pdm_metric PROPERTIES EXPORT_NAME metric)
target_link_libraries(pdm_metric INTERFACE pdm Ceres::ceres)
add_library(pdm_masonry INTERFACE)
add_library(pdm::masonry ALIAS pdm_masonry)
set_target_properties(pdm_masonry PROPERTIES EXPORT_NAME masonry)
target_link_libraries(pdm_masonry INTERFACE pdm_metric PkgConfig::IPOPT)

# Flags for pdm's own translation units (tests, benchmarks, tools), not for users.
add_library(pdm_warnings INTERFACE)
# -Wmaybe-uninitialized is off: GCC 12 reports false positives inside
# Boost.Geometry (rescale_policy 'factor') and Eigen wherever their code is
# inlined into ours, and the pragma cannot reach every inlining site.
# -Wrestrict is off for GCC 12 PR105651 ("literal" + std::string&& at -O3).
target_compile_options(pdm_warnings INTERFACE -Wall -Wextra -Wno-maybe-uninitialized -Wno-restrict $<$<BOOL:${PDM_WERROR}>:-Werror>)
if(PDM_SANITIZE)
  target_compile_options(pdm_warnings INTERFACE -fsanitize=${PDM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(pdm_warnings INTERFACE -fsanitize=${PDM_SANITIZE})
endif()

# pdm_instances (pdm::instances): the templates of include/pdm/instances.hpp
# compiled once per D (2..5): PowerDiagram<D>, RegularTriangulation<D> and
# the solvers the tools use, for the default traits. pdm's own tests, tools
# and benchmarks link it; it is installed, so that a user's project links it
# too and includes pdm/pdm.hpp without parsing CGAL (PDM_INSTANCES_LINKED
# selects the declarations of pdm/instances/power_diagram.hpp).
option(PDM_BUILD_INSTANCES "Build and install the compiled instances (pdm::instances)" ON)
if(PDM_BUILD_INSTANCES OR PDM_BUILD_TESTS OR PDM_BUILD_EXAMPLES OR PDM_BUILD_BENCHMARKS)
  add_library(pdm_instances STATIC)
  foreach(dim 2 3 4 5)
    add_library(pdm_instances_${dim} OBJECT examples/instances/instances.cpp)
    target_link_libraries(pdm_instances_${dim} PRIVATE pdm pdm_warnings)
    target_compile_definitions(pdm_instances_${dim} PRIVATE PDM_DIMENSION=${dim})
    target_sources(pdm_instances PRIVATE $<TARGET_OBJECTS:pdm_instances_${dim}>)
  endforeach()
  target_link_libraries(pdm_instances PUBLIC pdm)
  target_compile_definitions(pdm_instances INTERFACE $<INSTALL_INTERFACE:PDM_INSTANCES_LINKED>)
  set_target_properties(pdm_instances PROPERTIES EXPORT_NAME instances)
  add_library(pdm::instances ALIAS pdm_instances)
  install(TARGETS pdm_instances EXPORT pdmTargets)
endif()

install(TARGETS pdm pdm_metric pdm_masonry EXPORT pdmTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT pdmTargets NAMESPACE pdm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pdm)
install(FILES cmake/FindPdmCholmod.cmake cmake/FindPdmStb.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pdm)
configure_package_config_file(cmake/pdmConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/pdmConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pdm)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pdmConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pdmConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/pdmConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pdm)

if(PDM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(PDM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PDM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
