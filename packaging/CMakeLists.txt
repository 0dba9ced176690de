# Install layout (GNUInstallDirs) of what `focal` needs beside its executable: the presets, the docs,
# the desktop entry and icon; and the Debian package (`cpack -G DEB`), whose Depends are the shared
# libraries actually linked (dpkg-shlibdeps). METHOD: none (docs/DEVELOPING.md, "Install and package").

# app/core/preset_lookup.cpp finds these from the executable: keep the two in step.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/presets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/focal/presets
        FILES_MATCHING PATTERN "*.json" PATTERN "README.md")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
if(FOCAL_BUILD_GUI)
    install(FILES focal.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
    install(FILES focal.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
endif()

set(CPACK_PACKAGE_NAME focal)
set(CPACK_PACKAGE_CONTACT "Focal developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Focal region-based volume rendering workbench for CT data")
set(CPACK_PACKAGE_DESCRIPTION "A research workbench that renders a user-placed focal region of a \
CT volume in detail and its context as a boundary mask, depth-based MIP, isosurface or DVR, with \
headless render, compare and benchmark commands.")
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# libepoxy opens libGL and libEGL at run time, so dpkg-shlibdeps cannot see them.
if(FOCAL_BUILD_GUI OR FOCAL_BUILD_GL)
    set(CPACK_DEBIAN_PACKAGE_DEPENDS "libgl1, libegl1")
endif()
include(CPack)
