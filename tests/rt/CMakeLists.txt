# Tests of the real-time loop and hardware interfaces (src/rt/): one line per test (tests/CMakeLists.txt defines cadapt_test).
cadapt_test(realtime_loop_test)
cadapt_test(udp_protocol_test)
cadapt_test(comedi_test)
cadapt_test(hardware_run_test)
cadapt_test(hil_test CLI)
cadapt_test(plant_server_test)
cadapt_test(hardware_config_test)
