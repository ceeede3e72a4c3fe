# Platforms: one folder per architecture variant, each a wiring of models/ components.
file(GLOB_RECURSE LNT_VARIANT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(LNT_VARIANT_SOURCES)
    add_library(lnt_variants STATIC ${LNT_VARIANT_SOURCES})
    target_link_libraries(lnt_variants PUBLIC lnt_models lnt_core)
    lnt_precompile_systemc(lnt_variants)
endif()
