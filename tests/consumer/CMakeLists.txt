# Installs pdm into a temporary prefix and builds a tiny consumer project (the
# README snippet) and the example examples/your_own_complex
# against it with find_package(pdm), linking pdm::pdm (header-only) and
# pdm::instances (compiled: the build tree's pdm_instances, installed).
add_test(NAME install_and_consume
  COMMAND ${CMAKE_COMMAND}
    -DPDM_SOURCE=${PROJECT_SOURCE_DIR}
    -DPDM_BINARY=${PROJECT_BINARY_DIR}
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.cmake)
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 900)
