# The configuration (yaml-cpp) and building a run from it: robot, controller, plant, loop.
cadapt_library(config config_reader.cpp config_writer.cpp config_validate.cpp config_bounds.cpp
               robot.cpp urdf_defaults.cpp urdf_startup.cpp factory.cpp benchmark.cpp
               DEPS cadapt_sim cadapt_rt cadapt_io cadapt_urdf PRIVATE_DEPS yaml-cpp fmt::fmt)
