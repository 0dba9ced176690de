# focal_io: files <-> our types. The only code that includes ITK, nlohmann/json and stb.
# ITK's UseITK is directory-scoped (it registers the IO factories), which is why ITK lives here alone;
# its headers are added as SYSTEM so that our warning set does not fire inside them.
find_package(ITK 5.2 REQUIRED COMPONENTS
    ITKCommon ITKIOImageBase ITKIONRRD ITKIOGDCM ITKIOMeta ITKIONIFTI)
include(${ITK_USE_FILE})
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(ZLIB REQUIRED)  # io checks .nii.gz payload lengths itself (ITK reads them short silently)

add_library(focal_io STATIC
    volume_loader.cpp
    image_io.cpp
    preset_io.cpp
    dicom_loader.cpp
    itk_file_loader.cpp
)
target_include_directories(focal_io SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_link_libraries(focal_io
    PUBLIC focal_renderer
    PRIVATE ${ITK_LIBRARIES} ZLIB::ZLIB nlohmann_json::nlohmann_json PkgConfig::STB focal_warnings)
