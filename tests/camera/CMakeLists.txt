# The Aravis camera source end to end (label camera): `slipnav run` with camera.source aravis
# against two arv-fake-gv-camera-0.8 in a private network namespace (fake_gv_run.sh); no skip:
# without Aravis or user namespaces it fails.
if(SLIPNAV_UNIT_TESTS_ONLY OR NOT SLIPNAV_BUILD_TESTS)
  return()
endif()
add_test(NAME camera.aravis_fake_gv
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fake_gv_run.sh $<TARGET_FILE:slipnav> ${CMAKE_BINARY_DIR}/test-out/camera)
set_tests_properties(camera.aravis_fake_gv PROPERTIES LABELS "camera;integration;noheap" TIMEOUT 300)
