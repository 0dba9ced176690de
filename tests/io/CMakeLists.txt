# io tests: ITK writes the inputs (an independent writer), io reads them back. UseITK is
# directory-scoped (it registers the IO factories), so the ITK-using test writer lives here.
find_package(ITK 5.2 REQUIRED COMPONENTS
    ITKCommon ITKIOImageBase ITKIONRRD ITKIOGDCM ITKIOMeta ITKIONIFTI)
include(${ITK_USE_FILE})
focal_add_gtest(io_tests unit 300
    itk_test_writers.cpp
    volume_loader_test.cpp
    dicom_loader_test.cpp
    hostile_inputs_test.cpp
    image_io_test.cpp
    preset_io_test.cpp
    preset_upgrade_test.cpp
    reader_messages_test.cpp
    preset_tau_mode_test.cpp
    LIBS focal_io ${ITK_LIBRARIES})
target_include_directories(io_tests SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
if(FOCAL_SANITIZE)
    # The test-side ITK writers are ITK's code, not ours: instrumenting their template instances
    # took 48 s of the sanitizer build's compile time on 2 cores (12 s without). io's readers,
    # which parse what they write, stay instrumented.
    set_source_files_properties(itk_test_writers.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=all")
endif()

# `focal info` / `focal convert` end to end: the dims line format, and a failure that is a message
# and exit code 2, not a signal (ctest reports a signal as "Exception", never as a regex pass).
if(TARGET focal)
    add_test(NAME cli.info_phantom COMMAND focal info phantom:32x32x8)
    set_tests_properties(cli.info_phantom PROPERTIES LABELS unit TIMEOUT 60
        PASS_REGULAR_EXPRESSION "dims: +32 x 32 x 8 .*percentiles: .*histogram .*load time: ")
    # --verbose is accepted by `info`; without reader warnings (the phantom) no reader line and no
    # stderr text at all.
    add_test(NAME cli.info_verbose_phantom_quiet COMMAND sh -c
        "\"$1\" info phantom:32x32x8 --verbose 2>&1 >/dev/null | grep -q . && exit 1; \"$1\" info phantom:32x32x8 --verbose | grep -q '^reader:' && exit 1; exit 0"
        sh $<TARGET_FILE:focal>)
    set_tests_properties(cli.info_verbose_phantom_quiet PROPERTIES LABELS unit TIMEOUT 60)
    # `focal features --tau auto` names the noise estimate and the tau it gave.
    add_test(NAME cli.features_tau_auto COMMAND sh -c
        "d=$(mktemp -d) && \"$1\" features phantom:64x64x16 --out \"$d\" --tau auto; r=$?; rm -rf \"$d\"; exit $r"
        sh $<TARGET_FILE:focal>)
    set_tests_properties(cli.features_tau_auto PROPERTIES LABELS unit TIMEOUT 120
        PASS_REGULAR_EXPRESSION "noise: sigma_n [0-9.]+ HU, operator gain [0-9.]+ /mm: tau = 4 x ")
    add_test(NAME cli.info_missing_file COMMAND focal info /nonexistent/volume.nrrd)
    set_tests_properties(cli.info_missing_file PROPERTIES LABELS unit TIMEOUT 60 WILL_FAIL TRUE)
    add_test(NAME cli.info_missing_file_message COMMAND focal info /nonexistent/volume.nrrd)
    set_tests_properties(cli.info_missing_file_message PROPERTIES LABELS unit TIMEOUT 60
        PASS_REGULAR_EXPRESSION "focal: error: /nonexistent/volume.nrrd: not found")
    add_test(NAME cli.convert_phantom COMMAND sh -c
        "d=$(mktemp -d) && \"$1\" convert phantom:32x32x8 \"$d/cli_convert.nrrd\"; r=$?; rm -rf \"$d\"; exit $r"
        sh $<TARGET_FILE:focal>)
    set_tests_properties(cli.convert_phantom PROPERTIES LABELS unit TIMEOUT 60
        PASS_REGULAR_EXPRESSION "wrote .*cli_convert.nrrd: 32 x 32 x 8, int16")
endif()

# Reference decode with plain ITK for the load benchmark (docs/bench/load_liver.txt); not a test.
if(FOCAL_BUILD_BENCH)
    add_executable(itk_reference_load itk_reference_load.cpp)
    target_include_directories(itk_reference_load SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
    target_link_libraries(itk_reference_load PRIVATE ${ITK_LIBRARIES} focal_warnings)
endif()
