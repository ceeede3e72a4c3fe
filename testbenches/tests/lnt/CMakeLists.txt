lnt_add_gtest(lnt LABEL lnt
    SOURCES test_stages.cpp test_lut.cpp test_float_ref.cpp test_regression.cpp test_int128.cpp
    LIBS lnt_core lnt_streams lnt_report lnt_opencv)
lnt_add_gtest(conformance LABEL conformance
    SOURCES test_conformance.cpp
    LIBS lnt_core lnt_streams nlohmann_json::nlohmann_json)
