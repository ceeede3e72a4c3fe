lnt_add_gtest(camera LABEL models SOURCES test_camera.cpp LIBS lnt_models SYSTEMC)
