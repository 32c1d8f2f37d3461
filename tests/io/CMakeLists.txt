# Tests of the files a run writes and of the input files it reads (src/io/): one line per test
# (tests/CMakeLists.txt defines cadapt_test).
cadapt_test(checked_write_test)
cadapt_test(output_dir_test)
cadapt_test(process_test)
cadapt_test(figures_test)
cadapt_test(summary_test)
cadapt_test(joint_outputs_test)
cadapt_test(input_file_test)
cadapt_test(json_test)
cadapt_test(html_report_test)
