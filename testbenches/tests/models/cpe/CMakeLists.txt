# The V3 processing elements: the base (timed BRAM port, jobs, statistics), CPE1 and the scoring
# elements, each in its own test binary.
foreach(t processing_element roi_cpe scoring_cpe)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.cpp)
        lnt_add_gtest(cpe_${t} LABEL models SOURCES test_${t}.cpp LIBS lnt_models SYSTEMC)
    endif()
endforeach()
