# Stereo: rectification over fixed maps, census/SGM dense matching, reprojection to the levelled
# rover frame. OpenCV only computes the rectification maps at init (and is the reference in tests).
add_library(slipnav_stereo STATIC SgmMatcher.cpp)
target_link_libraries(slipnav_stereo PUBLIC slipnav_framework slipnav_interfaces)
# The matcher's inner loops are written for the vectoriser (generic vectors, fixed trip counts).
target_compile_options(slipnav_stereo PRIVATE $<$<CONFIG:Release>:-O3>)

slipnav_add_gtest(NAME test_stereo SOURCES test_sgm_matcher.cpp LIBS slipnav_stereo)
