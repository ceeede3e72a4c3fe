# The PNG writer, its files read back by OpenCV's decoder (libpng), an independent reader.
lnt_add_gtest(png LABEL report SOURCES test_png.cpp LIBS lnt_report lnt_opencv)
