lnt_add_gtest(camera LABEL models SOURCES test_camera.cpp LIBS lnt_models SYSTEMC)
# sc_main sits in a static library that nothing before libsystemc references: pull it in.
