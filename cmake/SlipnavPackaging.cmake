# Install rules and the Debian package (CPack DEB), included once from the top-level CMakeLists.
#   cross build:  make package-arm64   (= cd build/cross-aarch64 && cpack -G DEB)
# Contents: /usr/bin/slipnav; /etc/slipnav/rover.yaml (a conffile: local edits survive upgrades);
# /usr/share/slipnav/models/ (model files from -DSLIPNAV_MODELS_DIR=DIR, else empty with a README);
# /lib/systemd/system/slipnav.service; /usr/share/doc/slipnav/deploy.md; /var/lib/slipnav/record
# made by postinst. Package architecture from the target processor (arm64, armhf, amd64, s390x).
if(NOT TARGET slipnav)
  return()
endif()

set(SLIPNAV_MODELS_DIR "" CACHE PATH "Directory of trained model files to ship in the package (optional)")

install(TARGETS slipnav RUNTIME DESTINATION bin)
install(FILES ${PROJECT_SOURCE_DIR}/toolchain/rover.yaml DESTINATION /etc/slipnav)
install(FILES ${PROJECT_SOURCE_DIR}/toolchain/slipnav.service DESTINATION /lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/toolchain/models-README.txt DESTINATION share/slipnav/models RENAME README)
if(SLIPNAV_MODELS_DIR)
  install(DIRECTORY ${SLIPNAV_MODELS_DIR}/ DESTINATION share/slipnav/models)
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/docs/deploy.md)
  install(FILES ${PROJECT_SOURCE_DIR}/docs/deploy.md DESTINATION share/doc/slipnav)
endif()

set(_slipnav_deb_arch ${CMAKE_SYSTEM_PROCESSOR})
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(_slipnav_deb_arch arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
  set(_slipnav_deb_arch armhf)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  set(_slipnav_deb_arch amd64)
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME slipnav)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "slipnav")
set(CPACK_PACKAGE_CONTACT "slipnav maintainers <slipnav@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Onboard visual prediction of rover slip (flight software)")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${_slipnav_deb_arch})
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
# Runtime libraries of the OpenCV modules slipnav links (bookworm's 4.6 packages), libstdc++, libc.
set(CPACK_DEBIAN_PACKAGE_DEPENDS
  "libc6 (>= 2.36), libstdc++6 (>= 12), libgcc-s1, libopencv-core406, libopencv-imgproc406, libopencv-imgcodecs406, libopencv-calib3d406, libopencv-features2d406")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "can-utils")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
  ${PROJECT_SOURCE_DIR}/toolchain/deb/conffiles
  ${PROJECT_SOURCE_DIR}/toolchain/deb/postinst
  ${PROJECT_SOURCE_DIR}/toolchain/deb/prerm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
