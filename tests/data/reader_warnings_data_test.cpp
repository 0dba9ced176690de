// Data test (label data): the GE head series loads without a line of ITK or GDCM text on stderr,
// as is and with a duplicated element in every file (which GDCM warns about, once per read): the
// warnings are on the volume's info, merged into one message, and make one summary line.
// docs/IO.md ("Reader messages"). Skipped when ../shared/data is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "io/volume_loader.h"
#include "tests/test_util.h"

namespace focal::test {
namespace {

namespace fs = std::filesystem;

// Repeats the Modality element (0008,0060, explicit VR little endian as these files are) right
// after itself. Returns false when it is not there.
bool duplicateModalityElement(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    const std::size_t at = bytes.find(std::string("\x08\x00\x60\x00"
                                                  "CS",
                                                  6),
                                      132);
    if (at == std::string::npos || at + 8 > bytes.size()) {
        return false;
    }
    const std::size_t length = static_cast<unsigned char>(bytes[at + 6]) |
                               static_cast<std::size_t>(static_cast<unsigned char>(bytes[at + 7]))
                                   << 8;
    const std::string element = bytes.substr(at, 8 + length);
    bytes.insert(at + element.size(), element);
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return static_cast<bool>(out);
}

TEST(RealDataReaderWarnings, GeHeadLoadsWithoutReaderTextOnStderr) {
    FOCAL_REQUIRE_DATA(data);
    testing::internal::CaptureStderr();
    const VolumePtr v = io::loadVolume((data / "head_ct_ge_gantry_tilt").string());
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
    RecordProperty("reader_warnings", std::to_string(v->info().readerWarnings.size()));
}

TEST(RealDataReaderWarnings, GeHeadWithADuplicatedElementGivesOneSummaryLineAndNoStderr) {
    FOCAL_REQUIRE_DATA(data);
    TempDir dir;
    int files = 0;
    for (const auto& entry : fs::directory_iterator(data / "head_ct_ge_gantry_tilt")) {
        const fs::path copy = dir / entry.path().filename().string();
        fs::copy_file(entry.path(), copy);
        ASSERT_TRUE(duplicateModalityElement(copy)) << copy;
        ++files;
    }
    testing::internal::CaptureStderr();
    const VolumePtr v = io::loadVolume(dir.path().string());
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
    ASSERT_EQ(v->info().readerWarnings.size(), 1u);
    EXPECT_GE(v->info().readerWarnings.front().count, static_cast<std::uint64_t>(files));
    const std::string line = io::readerWarningSummary(v->info(), "--verbose lists them");
    RecordProperty("summary", line);
    EXPECT_EQ(line.find('\n'), std::string::npos);
    EXPECT_NE(line.find("reader warnings, e.g. \"DataElement: (0008,0060)"), std::string::npos)
        << line;
}

}  // namespace
}  // namespace focal::test
