# A configuration run into a results folder (`cadapt simulate`), several compared side by side
# (`cadapt compare`), a log identified and a trajectory optimized on a configuration (`cadapt
# identify`, `cadapt excite`): what the command line and the Python module call.
cadapt_library(experiment run_folder.cpp compare.cpp identification.cpp excitation.cpp sweep.cpp
               sweep_plan.cpp sweep_figures.cpp
               html_reports.cpp
               DEPS cadapt_config cadapt_io cadapt_ident PRIVATE_DEPS fmt::fmt Threads::Threads yaml-cpp)
