# CHOLMOD from Debian's libsuitesparse-dev (it ships no CMake config).
# Defines the imported target pdm::cholmod.
find_path(PDM_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(PDM_CHOLMOD_LIBRARY cholmod)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(PdmCholmod REQUIRED_VARS PDM_CHOLMOD_LIBRARY PDM_CHOLMOD_INCLUDE_DIR)
if(PdmCholmod_FOUND AND NOT TARGET pdm::cholmod)
  add_library(pdm::cholmod UNKNOWN IMPORTED)
  set_target_properties(pdm::cholmod PROPERTIES
    IMPORTED_LOCATION "${PDM_CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${PDM_CHOLMOD_INCLUDE_DIR}"
    INTERFACE_COMPILE_DEFINITIONS PDM_HAVE_CHOLMOD)
endif()
