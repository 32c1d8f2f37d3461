# Offline identification from logs (`cadapt identify`) and exciting trajectories (`cadapt
# excite`): the controller's swapping filter stacked over a log, weighted least squares, the
# condition number of a trajectory's regressor minimized with NLopt, the physically consistent
# fit (log-Cholesky bodies, Ipopt) (docs/identification.md).
cadapt_library(ident log_data.cpp log_grid.cpp log_filters.cpp regression.cpp identify.cpp report.cpp report_files.cpp
               excite.cpp excite_optimize.cpp pseudo_inertia.cpp feasible.cpp feasible_fit.cpp
               feasible_ipopt.cpp urdf_out.cpp
               DEPS cadapt_model cadapt_control cadapt_io PRIVATE_DEPS cadapt_urdf fmt::fmt)
if(CADAPT_HAS_NLOPT)
  target_link_libraries(cadapt_ident PRIVATE NLopt::nlopt)
  target_compile_definitions(cadapt_ident PRIVATE CADAPT_HAS_NLOPT=1)
endif()
if(CADAPT_HAS_IPOPT)
  target_link_libraries(cadapt_ident PRIVATE PkgConfig::IPOPT)
  target_compile_definitions(cadapt_ident PRIVATE CADAPT_HAS_IPOPT=1)
endif()
# --urdf-out edits the URDF with tinyxml2 (Debian libtinyxml2-dev, through pkg-config).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET GLOBAL tinyxml2)
target_link_libraries(cadapt_ident PRIVATE PkgConfig::TINYXML2)
