# stb_image from Debian's libstb-dev: the header <stb/stb_image.h> and the
# compiled implementation in libstb (so no TU needs STB_IMAGE_IMPLEMENTATION).
# Defines the imported target pdm::stb.
find_path(PDM_STB_INCLUDE_DIR stb/stb_image.h)
find_library(PDM_STB_LIBRARY stb)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(PdmStb REQUIRED_VARS PDM_STB_LIBRARY PDM_STB_INCLUDE_DIR)
if(PdmStb_FOUND AND NOT TARGET pdm::stb)
  add_library(pdm::stb UNKNOWN IMPORTED)
  set_target_properties(pdm::stb PROPERTIES
    IMPORTED_LOCATION "${PDM_STB_LIBRARY}"
    INTERFACE_COMPILE_DEFINITIONS PDM_HAVE_STB)
  if(NOT PDM_STB_INCLUDE_DIR STREQUAL "/usr/include")  # never -isystem /usr/include
    set_target_properties(pdm::stb PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${PDM_STB_INCLUDE_DIR}")
  endif()
endif()
