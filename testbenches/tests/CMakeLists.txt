# Tests mirror the source layout: tests/<folder> covers src/<folder>, models/<family> and so on.
foreach(dir config lnt streams report cli)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
        add_subdirectory(${dir})
    endif()
endforeach()
# One CMakeLists.txt per model family, so each family's tests are added by its own folder.
file(GLOB LNT_MODEL_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/models/*)
foreach(dir ${LNT_MODEL_TEST_DIRS})
    if(EXISTS ${dir}/CMakeLists.txt)
        add_subdirectory(${dir})
    endif()
endforeach()
