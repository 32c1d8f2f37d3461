# Opening a file a user names (a configuration, a URDF, an MJCF, a CSV log): a regular file within
# a bound for its kind, checked on the open descriptor (include/cadapt/io/input_file.hpp). A target
# of its own without dependencies, so that every layer that reads a file uses it, also those below
# io (model's URDF loader, sim's MuJoCo plant).
cadapt_library(input input_file.cpp PRIVATE_DEPS fmt::fmt)
# Files a run writes: the CSV log, metrics.json, checked writes, atomic output folders, the
# figures (gnuplot, run without a shell) and the report of a comparison; reading a CSV back.
cadapt_library(io csv_log.cpp json.cpp metrics_json.cpp checked_write.cpp output_dir.cpp process.cpp
               figures.cpp figures_joints.cpp summary.cpp run_report.cpp csv_read.cpp
               html_report.cpp html_report_script.cpp
               DEPS cadapt_sim cadapt_input PRIVATE_DEPS fmt::fmt)
