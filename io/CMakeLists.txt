# focal_io: files <-> our types. The only code that includes ITK, nlohmann/json and stb.
# ITK's UseITK is directory-scoped (it registers the IO factories), which is why ITK lives here alone;
# its headers are added as SYSTEM so that our warning set does not fire inside them.
find_package(ITK 5.2 REQUIRED COMPONENTS
    ITKCommon ITKIOImageBase ITKIONRRD ITKIOGDCM ITKIOMeta ITKIONIFTI)
include(${ITK_USE_FILE})
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
# gdcm::Trace (reader_messages.cpp) is GDCM's own API: the GDCM that ITK's GDCMImageIO links
# (Debian's libgdcm-dev). Found directly because ITK's ITKGDCM component pulls in GDCM's CMake
# package, which warns about every GDCM command-line tool that is not installed.
find_path(FOCAL_GDCM_INCLUDE_DIR gdcmTrace.h PATH_SUFFIXES gdcm-3.0 REQUIRED)
find_library(FOCAL_GDCM_COMMON_LIBRARY gdcmCommon REQUIRED)
find_package(ZLIB REQUIRED)  # io checks .nii.gz payload lengths itself (ITK reads them short silently)

add_library(focal_io STATIC
    volume_loader.cpp
    image_io.cpp
    preset_io.cpp
    preset_upgrade.cpp
    nearest_name.cpp
    autosave_io.cpp
    dicom_loader.cpp
    itk_file_loader.cpp
    reader_messages.cpp
)
target_include_directories(focal_io SYSTEM PRIVATE ${ITK_INCLUDE_DIRS} ${FOCAL_GDCM_INCLUDE_DIR})
target_link_libraries(focal_io
    PUBLIC focal_renderer
    PRIVATE ${ITK_LIBRARIES} ${FOCAL_GDCM_COMMON_LIBRARY} ZLIB::ZLIB nlohmann_json::nlohmann_json PkgConfig::STB focal_warnings)
