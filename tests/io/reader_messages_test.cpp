// Reader messages: what GDCM and ITK print during a load is collected on the volume's info,
// merged with counts and never written to stderr; the parser and the one-line summary.
// METHOD: none (docs/IO.md, "Reader messages").
#include "io/reader_messages.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "io/volume_loader.h"
#include "tests/io/io_test_helpers.h"

namespace focal::test {
namespace {

// Repeats the file's Modality element (0008,0060) right after itself (explicit VR little endian
// with its 2-byte length, or implicit with a 4-byte one): GDCM keeps the first and warns about
// the duplicate. Returns false if the element is absent.
bool duplicateModalityElement(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    const std::string tag("\x08\x00\x60\x00", 4);
    const std::size_t at = bytes.find(tag, 132);
    if (at == std::string::npos || at + 8 > bytes.size()) {
        return false;
    }
    const auto byte = [&](std::size_t i) {
        return static_cast<std::size_t>(static_cast<unsigned char>(bytes[i]));
    };
    const bool explicitVr = bytes.compare(at + 4, 2, "CS") == 0;
    const std::size_t length =
        explicitVr ? byte(at + 6) | byte(at + 7) << 8
                   : byte(at + 4) | byte(at + 5) << 8 | byte(at + 6) << 16 | byte(at + 7) << 24;
    if (at + 8 + length > bytes.size()) {
        return false;
    }
    const std::string element = bytes.substr(at, 8 + length);
    bytes.insert(at + element.size(), element);
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return static_cast<bool>(out);
}

std::uint64_t totalCount(const VolumeInfo& info) {
    std::uint64_t total = 0;
    for (const ReaderWarning& w : info.readerWarnings) {
        total += w.count;
    }
    return total;
}

TEST(ReaderMessages, CleanSeriesHasNoReaderWarnings) {
    TempDir dir;
    SeriesSpec s;
    s.nz = 4;
    writeSeries(dir.path(), s);
    const VolumePtr v = io::loadVolume(dir.path().string());
    EXPECT_TRUE(v->info().readerWarnings.empty());
    EXPECT_EQ(io::readerWarningSummary(v->info(), "--verbose lists them"), "");
}

TEST(ReaderMessages, GdcmWarningsAreCollectedMergedCountedAndNotPrinted) {
    TempDir dir;
    SeriesSpec s;
    s.nz = 4;
    for (const std::string& file : writeSeries(dir.path(), s)) {
        ASSERT_TRUE(duplicateModalityElement(file)) << file;
    }
    testing::internal::CaptureStderr();
    const VolumePtr v = io::loadVolume(dir.path().string());
    const std::string printed = testing::internal::GetCapturedStderr();
    EXPECT_EQ(printed, "");
    ASSERT_EQ(v->dims(), ivec3(s.nx, s.ny, s.nz));
    // Every slice warns the same way: one message, counted once per slice read at least.
    ASSERT_EQ(v->info().readerWarnings.size(), 1u);
    const ReaderWarning& w = v->info().readerWarnings.front();
    EXPECT_NE(w.text.find("already found"), std::string::npos) << w.text;
    EXPECT_EQ(w.text.find("Warning: In"), std::string::npos) << w.text;
    EXPECT_GE(w.count, static_cast<std::uint64_t>(s.nz));
    EXPECT_EQ(totalCount(v->info()), w.count);
}

TEST(ReaderMessages, ParserDropsHeadersAndObjectAddressesAndMergesRepeats) {
    const std::string gdcm =
        "Warning: In ./Source/X/gdcmA.cxx, line 12, function void f()\n"
        "Missing dict entry   (01f1,1054)\n\n\n"
        "Warning: In ./Source/X/gdcmA.cxx, line 12, function void f()\n"
        "Missing dict entry (01f1,1054)\n\n\n"
        "Error: In ./Source/X/gdcmB.cxx, line 7, function void g()\n"
        "Fragment could not be read\n\n\n";
    const auto messages = io::detail::parseReaderText(gdcm);
    ASSERT_EQ(messages.size(), 2u);
    EXPECT_EQ(messages[0].text, "Missing dict entry (01f1,1054)");
    EXPECT_EQ(messages[0].count, 2u);
    EXPECT_EQ(messages[1].text, "error: Fragment could not be read");
    EXPECT_EQ(messages[1].count, 1u);
    const auto itk = io::detail::parseReaderText(
        "WARNING: In /build/itkImageSeriesReader.hxx, line 480\n"
        "ImageSeriesReader (0x55d0c3a1b2c0): Non uniform sampling or missing slices detected\n\n");
    ASSERT_EQ(itk.size(), 1u);
    EXPECT_EQ(itk[0].text, "Non uniform sampling or missing slices detected");
}

TEST(ReaderMessages, SummaryIsOneLineWithTheTotalTheDifferentCountAndAnExample) {
    VolumeInfo info;
    info.readerWarnings = {{"Missing dict entry (01f1,1054)", 10}, {"another one", 2}};
    const std::string line = io::readerWarningSummary(info, "--verbose lists them");
    EXPECT_EQ(line,
              "12 reader warnings (2 different), e.g. \"Missing dict entry (01f1,1054)\"; "
              "--verbose lists them");
    EXPECT_EQ(line.find('\n'), std::string::npos);
}

}  // namespace
}  // namespace focal::test
