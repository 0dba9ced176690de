// Reference for the load benchmark: how long plain ITK takes to decode a DICOM folder
// (GDCMSeriesFileNames + ImageSeriesReader<short, 3>) and its peak RSS, to compare with `focal
// info --bench`. Not a test; run by hand (docs/IO.md). METHOD: none.
#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImage.h>
#include <itkImageSeriesReader.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

namespace {

double statusMiB(const char* field) {
    std::ifstream status("/proc/self/status");
    std::string key;
    while (status >> key) {
        if (key == field) {
            double kib = 0.0;
            status >> kib;
            return kib / 1024.0;
        }
        std::string rest;
        std::getline(status, rest);
    }
    return 0.0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: itk_reference_load DICOM_FOLDER [REPEAT]\n");
        return 1;
    }
    const int repeat = argc > 2 ? std::stoi(argv[2]) : 1;
    itk::Object::GlobalWarningDisplayOff();
    for (int r = 0; r < repeat; ++r) {
        const double before = statusMiB("VmRSS:");
        {
            std::ofstream clear("/proc/self/clear_refs");
            clear << "5";
        }
        const auto t0 = std::chrono::steady_clock::now();
        using Image = itk::Image<short, 3>;
        auto names = itk::GDCMSeriesFileNames::New();
        names->SetDirectory(argv[1]);
        const auto uids = names->GetSeriesUIDs();
        if (uids.empty()) {
            std::fprintf(stderr, "no series\n");
            return 1;
        }
        auto reader = itk::ImageSeriesReader<Image>::New();
        reader->SetImageIO(itk::GDCMImageIO::New());
        reader->SetFileNames(names->GetFileNames(uids.front()));
        reader->Update();
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        const auto size = reader->GetOutput()->GetLargestPossibleRegion().GetSize();
        const double imageMiB =
            static_cast<double>(size[0] * size[1] * size[2]) * sizeof(short) / 1048576.0;
        std::printf(
            "itk run %d: %lu x %lu x %lu, %.1f ms, peak RSS %.1f MiB (+%.1f MiB over %.1f MiB; "
            "image %.1f MiB)\n",
            r + 1, static_cast<unsigned long>(size[0]), static_cast<unsigned long>(size[1]),
            static_cast<unsigned long>(size[2]), ms, statusMiB("VmHWM:"),
            statusMiB("VmHWM:") - before, before, imageMiB);
    }
    return 0;
}
