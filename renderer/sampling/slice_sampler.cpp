// Slice views of a Volume for display (paper §6; METHOD §0 frames).
// The axis choice maximises |direction| over permutations so oblique and permuted grids still map.
// Histogram bins are half-open except the last, which includes maxValue.
#include "renderer/sampling/slice_sampler.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace focal {

const char* toString(SliceView view) {
    switch (view) {
        case SliceView::Axial:
            return "axial";
        case SliceView::Coronal:
            return "coronal";
        case SliceView::Sagittal:
            return "sagittal";
    }
    return "axial";
}

bool fromString(std::string_view word, SliceView& view) {
    for (SliceView v : kSliceViews) {
        if (word == toString(v)) {
            view = v;
            return true;
        }
    }
    return false;
}

std::array<int, 3> indexAxisForWorldAxis(const dmat3& direction) {
    static constexpr std::array<std::array<int, 3>, 6> kPerms{
        {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
    std::array<int, 3> best = kPerms[0];
    double bestScore = -1.0;
    for (const auto& p : kPerms) {
        // p[w] = index axis used for world axis w; direction[c][r] is column c (index axis), row r.
        double score = 0.0;
        for (int w = 0; w < 3; ++w) {
            score += std::abs(direction[p[static_cast<std::size_t>(w)]][w]);
        }
        if (score > bestScore + 1e-12) {
            bestScore = score;
            best = p;
        }
    }
    return best;
}

namespace {

struct ViewSpec {
    int sliceWorld;  // world axis normal to the view
    int uWorld;      // world axis along image right
    double uSign;    // +1: image right is the + world direction
    int vWorld;      // world axis along image down
    double vSign;
};

ViewSpec viewSpec(SliceView view) {
    switch (view) {
        case SliceView::Axial:  // right = +x (L), down = +y (P)
            return {2, 0, 1.0, 1, 1.0};
        case SliceView::Coronal:  // right = +x (L), down = -z (I)
            return {1, 0, 1.0, 2, -1.0};
        case SliceView::Sagittal:  // right = +y (P), down = -z (I)
            return {0, 1, 1.0, 2, -1.0};
    }
    return {2, 0, 1.0, 1, 1.0};
}

double at(const dvec3& v, int a) {
    return v[a];
}
int at(const ivec3& v, int a) {
    return v[a];
}

}  // namespace

SliceAxes sliceAxes(const VolumeGeometry& geometry, SliceView view) {
    const std::array<int, 3> axisOf = indexAxisForWorldAxis(geometry.direction);
    const ViewSpec spec = viewSpec(view);
    SliceAxes axes;
    axes.sliceAxis = axisOf[static_cast<std::size_t>(spec.sliceWorld)];
    axes.uAxis = axisOf[static_cast<std::size_t>(spec.uWorld)];
    axes.vAxis = axisOf[static_cast<std::size_t>(spec.vWorld)];
    axes.uFlip = geometry.direction[axes.uAxis][spec.uWorld] * spec.uSign < 0.0;
    axes.vFlip = geometry.direction[axes.vAxis][spec.vWorld] * spec.vSign < 0.0;
    axes.dimU = std::max(1, at(geometry.dims, axes.uAxis));
    axes.dimV = std::max(1, at(geometry.dims, axes.vAxis));
    axes.sliceCount = std::max(1, at(geometry.dims, axes.sliceAxis));
    axes.spacingU = at(geometry.spacingMm, axes.uAxis);
    axes.spacingV = at(geometry.spacingMm, axes.vAxis);
    return axes;
}

dvec3 indexFromImage(const SliceAxes& axes, double u, double v, double sliceIndex) {
    dvec3 index(0.0);
    index[axes.uAxis] = axes.uFlip ? double(axes.dimU) - 0.5 - u : u - 0.5;
    index[axes.vAxis] = axes.vFlip ? double(axes.dimV) - 0.5 - v : v - 0.5;
    index[axes.sliceAxis] = sliceIndex;
    return index;
}

dvec3 imageFromIndex(const SliceAxes& axes, const dvec3& index) {
    const double iu = index[axes.uAxis];
    const double iv = index[axes.vAxis];
    return {axes.uFlip ? double(axes.dimU) - 0.5 - iu : iu + 0.5,
            axes.vFlip ? double(axes.dimV) - 0.5 - iv : iv + 0.5, index[axes.sliceAxis]};
}

std::string orientationLetters(const dvec3& d) {
    static constexpr std::array<char, 3> kPlus{'L', 'P', 'S'};
    static constexpr std::array<char, 3> kMinus{'R', 'A', 'I'};
    const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    if (!(len > 0.0)) {
        return "";
    }
    std::array<int, 3> order{0, 1, 2};
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return std::abs(d[a]) > std::abs(d[b]); });
    std::string letters;
    for (std::size_t n = 0; n < 2; ++n) {
        const int a = order[n];
        const double c = d[a] / len;
        if (n == 0 || std::abs(c) > 0.3) {
            letters +=
                c > 0.0 ? kPlus[static_cast<std::size_t>(a)] : kMinus[static_cast<std::size_t>(a)];
        }
    }
    return letters;
}

std::array<std::string, 4> orientationLabels(const VolumeGeometry& geometry, SliceView view) {
    const SliceAxes axes = sliceAxes(geometry, view);
    const dvec3 right = geometry.direction[axes.uAxis] * (axes.uFlip ? -1.0 : 1.0);
    const dvec3 down = geometry.direction[axes.vAxis] * (axes.vFlip ? -1.0 : 1.0);
    return {orientationLetters(-right), orientationLetters(right), orientationLetters(-down),
            orientationLetters(down)};
}

void sampleSliceRgba8(const Volume& volume, const SliceAxes& axes, int sliceIndex,
                      double windowWidth, double windowLevel, std::vector<std::uint8_t>& rgba) {
    const std::size_t w = static_cast<std::size_t>(axes.dimU);
    const std::size_t h = static_cast<std::size_t>(axes.dimV);
    rgba.assign(w * h * 4, 0);
    const int s = std::clamp(sliceIndex, 0, axes.sliceCount - 1);
    const double width = windowWidth > 0.0 ? windowWidth : 1e-6;
    const double lo = windowLevel - 0.5 * width;
    const double scale = 255.0 / width;
    ivec3 idx(0);
    idx[axes.sliceAxis] = s;
    for (int q = 0; q < axes.dimV; ++q) {
        idx[axes.vAxis] = axes.vFlip ? axes.dimV - 1 - q : q;
        for (int p = 0; p < axes.dimU; ++p) {
            idx[axes.uAxis] = axes.uFlip ? axes.dimU - 1 - p : p;
            const double value = double(volume.value(idx.x, idx.y, idx.z));
            const double g = std::clamp((value - lo) * scale, 0.0, 255.0);
            const auto grey = static_cast<std::uint8_t>(std::lround(std::isfinite(g) ? g : 0.0));
            const std::size_t o =
                (static_cast<std::size_t>(q) * w + static_cast<std::size_t>(p)) * 4;
            rgba[o] = grey;
            rgba[o + 1] = grey;
            rgba[o + 2] = grey;
            rgba[o + 3] = 255;
        }
    }
}

Histogram computeHistogram(const Volume& volume, int bins) {
    Histogram hist;
    const std::size_t n = static_cast<std::size_t>(std::max(1, bins));
    hist.counts.assign(n, 0);
    hist.lo = double(volume.minValue());
    hist.hi = double(volume.maxValue());
    if (!(hist.hi > hist.lo)) {
        hist.hi = hist.lo + 1.0;
    }
    const double scale = double(n) / (hist.hi - hist.lo);
    for (std::size_t i = 0; i < volume.voxelCount(); ++i) {
        const double v = double(volume.valueAt(i));
        if (!std::isfinite(v)) {
            continue;
        }
        const double b = std::floor((v - hist.lo) * scale);
        const std::size_t bin = b <= 0.0 ? 0 : std::min(n - 1, static_cast<std::size_t>(b));
        ++hist.counts[bin];
    }
    return hist;
}

WindowLevel defaultWindow(const Volume& volume, const Histogram& histogram) {
    const VolumeInfo& info = volume.info();
    if (info.windowWidth > 0.0 && std::isfinite(info.windowWidth) &&
        std::isfinite(info.windowCenter)) {
        return {info.windowWidth, info.windowCenter};
    }
    const std::size_t n = histogram.counts.size();
    const std::size_t first = std::min(n, static_cast<std::size_t>(std::ceil(0.02 * double(n))));
    std::uint64_t total = 0;
    for (std::size_t b = first; b < n; ++b) {
        total += histogram.counts[b];
    }
    if (total == 0) {
        const double width = std::max(histogram.hi - histogram.lo, 1e-6);
        return {width, 0.5 * (histogram.hi + histogram.lo)};
    }
    // Bin edges of the 1st and 99th percentile (counts are integers: no drift).
    const std::uint64_t loTarget = total / 100;
    const std::uint64_t hiTarget = total - total / 100;
    std::uint64_t acc = 0;
    double loValue = histogram.lo;
    double hiValue = histogram.hi;
    bool loFound = false;
    for (std::size_t b = first; b < n; ++b) {
        acc += histogram.counts[b];
        if (!loFound && acc > loTarget) {
            loValue = histogram.lo + double(b) * histogram.binWidth();
            loFound = true;
        }
        if (acc >= hiTarget) {
            hiValue = histogram.lo + double(b + 1) * histogram.binWidth();
            break;
        }
    }
    const double width = std::max(hiValue - loValue, histogram.binWidth());
    return {width, 0.5 * (hiValue + loValue)};
}

}  // namespace focal
