file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
run(${CMAKE_COMMAND} -S ${PDM_SOURCE} -B ${WORK}/pdm-build -G ${GENERATOR}
    -DPDM_BUILD_TESTS=OFF -DPDM_BUILD_BENCHMARKS=OFF -DPDM_BUILD_EXAMPLES=OFF
    -DCMAKE_INSTALL_PREFIX=${WORK}/prefix)
run(${CMAKE_COMMAND} --install ${WORK}/pdm-build)
run(${CMAKE_COMMAND} -S ${PDM_SOURCE}/tests/consumer/project -B ${WORK}/app-build -G ${GENERATOR}
    -DCMAKE_PREFIX_PATH=${WORK}/prefix -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK}/app-build)
run(${WORK}/app-build/app)
if(NOT last_output MATCHES "total volume 1")
  message(FATAL_ERROR "consumer printed: ${last_output}")
endif()
# An example folder, copied as a user would, builds on its own against the install.
file(COPY ${PDM_SOURCE}/examples/your_own_complex DESTINATION ${WORK})
run(${CMAKE_COMMAND} -S ${WORK}/your_own_complex -B ${WORK}/example-build -G ${GENERATOR}
    -DCMAKE_PREFIX_PATH=${WORK}/prefix -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK}/example-build)
run(${WORK}/example-build/your_own_complex)
if(NOT last_output MATCHES "checks hold")
  message(FATAL_ERROR "the example printed: ${last_output}")
endif()
