find_package(CLI11 REQUIRED)
# Cairo (Debian: libcairo2-dev) draws the pictures of `pdm diagram`.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg cairo-pdf cairo-png)
# Scenes and reports (JSON) and user expressions of x, y, z (`pdm fluid`).
find_package(nlohmann_json 3 REQUIRED)
pkg_check_modules(MUPARSER REQUIRED IMPORTED_TARGET muparser)
# The pdm command-line tool: one source file per subcommand in examples/pdm/.
file(GLOB pdm_tool_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pdm/*.cpp)
add_executable(pdm_tool ${pdm_tool_sources})
set_target_properties(pdm_tool PROPERTIES OUTPUT_NAME pdm)
target_link_libraries(pdm_tool PRIVATE pdm::instances pdm_warnings CLI11::CLI11 PkgConfig::CAIRO
                      pdm::masonry nlohmann_json::nlohmann_json PkgConfig::MUPARSER)
install(TARGETS pdm_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Small programs a user copies (each one template instantiation).
file(GLOB example_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${example_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(example_${name} ${src})
  target_link_libraries(example_${name} PRIVATE pdm::pdm pdm_warnings)
endforeach()

# Procedural masonry shapes (examples/masonry/).
add_executable(example_masonry_shapes masonry/masonry_shapes.cpp)
target_link_libraries(example_masonry_shapes PRIVATE pdm::pdm pdm_warnings)
