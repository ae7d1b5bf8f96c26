# seaic's dependencies as targets, for seaic's own build and for seaicConfig.cmake (find_dependency on the
# consumer's side): Eigen3::Eigen, seaic::orocos_kdl (Debian's orocos_kdl config exports no target),
# urdfdom::urdfdom_model, console_bridge::console_bridge, seaic::tinyxml (the XML parser urdfdom reads with).
include(CMakeFindDependencyMacro)
macro(seaic_find_dependency)
  if(DEFINED CMAKE_FIND_PACKAGE_NAME)  # in seaicConfig.cmake: report a missing dependency as the package's
    find_dependency(${ARGV})
  else()
    find_package(${ARGV} REQUIRED)
  endif()
endmacro()
seaic_find_dependency(Eigen3 3.3 NO_MODULE)
seaic_find_dependency(orocos_kdl)
seaic_find_dependency(urdfdom)
seaic_find_dependency(console_bridge)
seaic_find_dependency(PkgConfig)
if(NOT TARGET seaic::orocos_kdl)
  add_library(seaic::orocos_kdl INTERFACE IMPORTED)
  set_target_properties(seaic::orocos_kdl PROPERTIES INTERFACE_LINK_LIBRARIES "${orocos_kdl_LIBRARIES}")
  # orocos_kdl_INCLUDE_DIRS also lists Eigen's directory, which Eigen3::Eigen provides.
  target_include_directories(seaic::orocos_kdl SYSTEM INTERFACE ${orocos_kdl_INCLUDE_DIRS})
endif()
if(NOT TARGET seaic::tinyxml)
  pkg_check_modules(SEAIC_TINYXML REQUIRED IMPORTED_TARGET tinyxml)
  add_library(seaic::tinyxml INTERFACE IMPORTED)
  set_target_properties(seaic::tinyxml PROPERTIES INTERFACE_LINK_LIBRARIES PkgConfig::SEAIC_TINYXML)
endif()
