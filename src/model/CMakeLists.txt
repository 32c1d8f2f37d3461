# Robot models and their regressors, friction models (docs/theory.md §2, §3, §7, §10): the
# two-link arm's closed forms and serial chains (spatial algebra, RNEA, CRBA, ABA, Christoffel C,
# the three regressors, base parameters): Eigen only.
cadapt_library(model robot_model.cpp two_link_arm.cpp friction.cpp
               chain.cpp chain_dynamics.cpp chain_coriolis.cpp chain_regressors.cpp
               base_parameters.cpp chain_arm.cpp
               DEPS Eigen3::Eigen)

# Serial chains from URDF (Debian: liburdfdom-dev; urdfdom's config file defines imported
# targets), and the twin written as URDF; the file opened through cadapt_input (src/io/).
find_package(urdfdom REQUIRED)
cadapt_library(urdf urdf.cpp urdf_chain.cpp urdf_inertia.cpp two_link_urdf.cpp
               DEPS cadapt_model PRIVATE_DEPS cadapt_input urdfdom::urdfdom_model fmt::fmt)
