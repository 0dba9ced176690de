// Builders for io tests: small ITK-written images and DICOM series with chosen geometry, values,
// file-name order and tags. Keeps every test file short and table-like.
// METHOD §0: positions in LPS mm; a series' slice k sits at origin + k * step (step may be
// sheared).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "io/volume_loader.h"
#include "tests/io/itk_test_writers.h"
#include "tests/test_util.h"

namespace focal::test {

// A 3-D image whose voxel value is a known function of its index.
inline TestImage makeImage(std::size_t nx, std::size_t ny, std::size_t nz, TestPixel pixel,
                           const std::function<double(std::size_t, std::size_t, std::size_t)>& f) {
    TestImage t;
    t.dims = {nx, ny, nz};
    t.pixel = pixel;
    t.values.reserve(nx * ny * nz);
    for (std::size_t k = 0; k < nz; ++k) {
        for (std::size_t j = 0; j < ny; ++j) {
            for (std::size_t i = 0; i < nx; ++i) {
                t.values.push_back(f(i, j, k));
            }
        }
    }
    return t;
}

inline double hashValue(std::size_t i, std::size_t j, std::size_t k) {
    return static_cast<double>((static_cast<long>(i * 37 + j * 101 + k * 1009) % 3000) - 1024);
}

// A DICOM series description: slice k at position origin + k-th offset, value f(i, j, k) stored.
struct SeriesSpec {
    int nx = 16;
    int ny = 12;
    int nz = 8;
    std::array<double, 3> origin{-20.0, -10.0, 50.0};
    std::array<double, 6> orientation{1, 0, 0, 0, 1, 0};
    std::vector<std::array<double, 3>> positions;  // empty: origin + k * sliceStep along the normal
    double sliceStepMm = 2.5;
    double spacingX = 0.7;
    double spacingY = 0.8;
    double slope = 1.0;
    double intercept = 0.0;
    std::string seriesUid = "1.2.826.0.1.3680043.2.1125.1";
    std::string prefix = "slice";
    bool shuffleNames = true;
    std::function<std::int16_t(int, int, int)> stored = [](int i, int j, int k) {
        return static_cast<std::int16_t>(i * 10 + j * 3 - k * 50 + 100);
    };
    std::function<void(TestDicomSlice&, int)> tweak;  // per-slice changes (padding, scout, ...)
};

inline std::array<double, 3> sliceNormal(const std::array<double, 6>& o) {
    return {o[1] * o[5] - o[2] * o[4], o[2] * o[3] - o[0] * o[5], o[0] * o[4] - o[1] * o[3]};
}

// Writes the series into dir; file names are shuffled (instance numbers follow the names) so that
// only the positions give the order. Returns the file paths in slice order.
inline std::vector<std::string> writeSeries(const std::filesystem::path& dir, const SeriesSpec& s) {
    std::filesystem::create_directories(dir);
    std::vector<int> order(static_cast<std::size_t>(s.nz));
    std::iota(order.begin(), order.end(), 0);
    if (s.shuffleNames) {
        std::mt19937 rng(7);
        std::shuffle(order.begin(), order.end(), rng);
    }
    const auto n = sliceNormal(s.orientation);
    std::vector<std::string> files(static_cast<std::size_t>(s.nz));
    for (int k = 0; k < s.nz; ++k) {
        TestDicomSlice d;
        d.nx = s.nx;
        d.ny = s.ny;
        d.orientation = s.orientation;
        d.spacingX = s.spacingX;
        d.spacingY = s.spacingY;
        d.sliceThickness = s.sliceStepMm;
        d.rescaleSlope = s.slope;
        d.rescaleIntercept = s.intercept;
        d.seriesUid = s.seriesUid;
        if (s.positions.empty()) {
            for (int a = 0; a < 3; ++a) {
                d.position[static_cast<std::size_t>(a)] =
                    s.origin[static_cast<std::size_t>(a)] +
                    k * s.sliceStepMm * n[static_cast<std::size_t>(a)];
            }
        } else {
            d.position = s.positions[static_cast<std::size_t>(k)];
        }
        d.stored.resize(static_cast<std::size_t>(s.nx * s.ny));
        for (int j = 0; j < s.ny; ++j) {
            for (int i = 0; i < s.nx; ++i) {
                d.stored[static_cast<std::size_t>(j * s.nx + i)] = s.stored(i, j, k);
            }
        }
        const int name = order[static_cast<std::size_t>(k)];
        d.instance = name + 1;
        if (s.tweak) {
            s.tweak(d, k);
        }
        const std::string file = (dir / (s.prefix + std::to_string(name))).string();
        writeTestDicomSlice(d, file);
        files[static_cast<std::size_t>(k)] = file;
    }
    return files;
}

}  // namespace focal::test
