lnt_add_gtest(coproc LABEL models SOURCES test_rgbfil.cpp LIBS lnt_models SYSTEMC)
lnt_add_gtest(coproc_stats LABEL models SOURCES test_rgbm.cpp test_rgbv.cpp LIBS lnt_models SYSTEMC)
lnt_add_gtest(coproc_clusters LABEL models SOURCES test_ac.cpp test_cms.cpp LIBS lnt_models SYSTEMC)
lnt_add_gtest(coproc_ps LABEL models SOURCES test_hd.cpp test_s.cpp LIBS lnt_models SYSTEMC)
