lnt_add_gtest(reports LABEL testbench SOURCES test_reports.cpp LIBS lnt_testbench lnt_report SYSTEMC)
lnt_add_gtest(timing_regression LABEL testbench SOURCES test_timing_regression.cpp
    LIBS lnt_testbench lnt_report SYSTEMC PROPERTIES COST 300)
lnt_add_gtest(faults LABEL testbench SOURCES test_faults.cpp LIBS lnt_testbench SYSTEMC)
lnt_add_gtest(trace LABEL testbench SOURCES test_trace.cpp
    LIBS lnt_testbench nlohmann_json::nlohmann_json SYSTEMC)
# Reports written as frames complete: the testbench's held state stays bounded (issue 11).
lnt_add_gtest(streamed_reports LABEL testbench SOURCES test_streamed_reports.cpp
    LIBS lnt_testbench lnt_report SYSTEMC)
