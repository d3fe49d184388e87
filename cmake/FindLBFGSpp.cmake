# LBFGSpp is header-only and Debian's liblbfgspp-dev ships no CMake config.
# Defines LBFGSpp_FOUND and the imported target LBFGSpp::LBFGSpp.
find_path(LBFGSpp_INCLUDE_DIR LBFGS.h)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(LBFGSpp DEFAULT_MSG LBFGSpp_INCLUDE_DIR)
if(LBFGSpp_FOUND AND NOT TARGET LBFGSpp::LBFGSpp)
  add_library(LBFGSpp::LBFGSpp INTERFACE IMPORTED)
  set_target_properties(LBFGSpp::LBFGSpp PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${LBFGSpp_INCLUDE_DIR}")
endif()
