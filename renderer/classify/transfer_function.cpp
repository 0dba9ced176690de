// TransferFunction evaluation, positive-opacity ranges, the zero-exact LUT bake, validation and
// the CT presets (METHOD §3). Exact results are computed in double from the control points.
// Choices: between breakpoints alpha is a sum of products of non-negative linear factors, so it
// is either zero on a whole open piece or positive on all of it: the midpoint decides.
#include "renderer/classify/transfer_function.h"

#include <limits>
#include <sstream>

namespace focal {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

dvec4 baseEval(const std::vector<TfPoint>& pts, double v) {
    if (pts.empty()) {
        return dvec4(0.0);
    }
    auto toD = [](const TfPoint& p) {
        return dvec4(dvec3(p.colour), static_cast<double>(p.alpha));
    };
    if (v < static_cast<double>(pts.front().valueHu)) {
        return toD(pts.front());
    }
    if (v >= static_cast<double>(pts.back().valueHu)) {
        return toD(pts.back());
    }
    // First point strictly above v; its predecessor is <= v, so the segment has positive width.
    const auto it = std::upper_bound(pts.begin(), pts.end(), v, [](double x, const TfPoint& p) {
        return x < static_cast<double>(p.valueHu);
    });
    const TfPoint& b = *it;
    const TfPoint& a = *(it - 1);
    const double t = (v - static_cast<double>(a.valueHu)) /
                     (static_cast<double>(b.valueHu) - static_cast<double>(a.valueHu));
    const dvec4 da = toD(a);
    const dvec4 db = toD(b);
    return dvec4(lerp(da.x, db.x, t), lerp(da.y, db.y, t), lerp(da.z, db.z, t),
                 lerp(da.w, db.w, t));
}

double objectWeight(const TfObject& o, double v) {
    const double lo = static_cast<double>(o.loHu);
    const double hi = static_cast<double>(o.hiHu);
    if (v >= lo && v <= hi) {
        return 1.0;
    }
    const double w = static_cast<double>(o.softEdgeHu);
    if (!(w > 0.0)) {
        return 0.0;
    }
    if (v < lo) {
        return v > lo - w ? 1.0 - (lo - v) / w : 0.0;
    }
    return v < hi + w ? 1.0 - (v - hi) / w : 0.0;
}

double clamp01(double x) {
    return x > 0.0 ? (x < 1.0 ? x : 1.0) : 0.0;  // NaN -> 0
}

// Premultiplied (r a, g a, b a, a) -> (r, g, b, a) with colour 0 where a == 0.
dvec4 unpremultiply(const dvec4& p) {
    const double a = clamp01(p.w);
    if (!(a > 0.0)) {
        return dvec4(0.0);
    }
    return dvec4(clamp01(p.x / a), clamp01(p.y / a), clamp01(p.z / a), a);
}

dvec4 premul(const dvec3& c, double a) {
    return dvec4(c * a, a);
}

// A copy whose values are all inside their valid ranges, so that the piecewise argument of the
// LUT holds even for a TF that failed validate(): alphas clamped to [0, 1] (NaN -> 0), points
// sorted, interval bounds ordered, soft edges >= 0.
TransferFunction sanitised(const TransferFunction& tf) {
    TransferFunction s = tf;
    auto c01 = [](float x) { return x > 0.0f ? (x < 1.0f ? x : 1.0f) : 0.0f; };
    std::vector<TfPoint> pts;
    for (TfPoint p : s.points) {
        if (!std::isfinite(p.valueHu)) {
            continue;
        }
        p.alpha = c01(p.alpha);
        p.colour = vec3(c01(p.colour.x), c01(p.colour.y), c01(p.colour.z));
        pts.push_back(p);
    }
    std::stable_sort(pts.begin(), pts.end(),
                     [](const TfPoint& a, const TfPoint& b) { return a.valueHu < b.valueHu; });
    s.points = pts;
    for (TfObject& o : s.objects) {
        o.opacity = c01(o.opacity);
        o.colour = vec3(c01(o.colour.x), c01(o.colour.y), c01(o.colour.z));
        if (!std::isfinite(o.loHu) || !std::isfinite(o.hiHu)) {
            o.enabled = false;
            o.loHu = 0.0f;
            o.hiHu = 0.0f;
            o.softEdgeHu = 0.0f;
            o.kind = TfObjectKind::HuInterval;
            o.opacity = 0.0f;
        }
        if (o.loHu > o.hiHu) {
            std::swap(o.loHu, o.hiHu);
        }
        if (!(o.softEdgeHu > 0.0f) || !std::isfinite(o.softEdgeHu)) {
            o.softEdgeHu = 0.0f;
        }
    }
    if (!(s.hRefMm > 0.0f) || !std::isfinite(s.hRefMm)) {
        s.hRefMm = 1.0f;
    }
    return s;
}

// Every value where alpha may have a kink or a jump, sorted and unique, each with its two
// neighbouring doubles so that one-sided limits at jumps are sampled.
std::vector<double> breakpoints(const TransferFunction& tf) {
    std::vector<double> b;
    for (const TfPoint& p : tf.points) {
        b.push_back(static_cast<double>(p.valueHu));
    }
    for (const TfObject& o : tf.objects) {
        if (o.kind != TfObjectKind::HuInterval) {
            continue;
        }
        const double lo = static_cast<double>(o.loHu);
        const double hi = static_cast<double>(o.hiHu);
        const double w = static_cast<double>(o.softEdgeHu);
        b.push_back(lo);
        b.push_back(hi);
        if (w > 0.0) {
            b.push_back(lo - w);
            b.push_back(hi + w);
        }
    }
    std::vector<double> all;
    all.reserve(3 * b.size());
    for (double x : b) {
        if (!std::isfinite(x)) {
            continue;
        }
        all.push_back(std::nextafter(x, -kInf));
        all.push_back(x);
        all.push_back(std::nextafter(x, kInf));
    }
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    return all;
}

// alpha at the test points of [x0, x1]: both ends, every breakpoint inside and the midpoint of
// every piece between consecutive test points. Returns (anyZero, anyPositive).
std::pair<bool, bool> alphaSigns(const TransferFunction& tf, const std::vector<double>& bps,
                                 double x0, double x1) {
    std::vector<double> xs;
    xs.push_back(x0);
    for (auto it = std::upper_bound(bps.begin(), bps.end(), x0); it != bps.end() && *it < x1;
         ++it) {
        xs.push_back(*it);
    }
    xs.push_back(x1);
    bool anyZero = false;
    bool anyPositive = false;
    auto test = [&](double x) {
        if (tf.evaluate(x).w > 0.0) {
            anyPositive = true;
        } else {
            anyZero = true;
        }
    };
    for (std::size_t i = 0; i < xs.size(); ++i) {
        test(xs[i]);
        if (i + 1 < xs.size() && xs[i + 1] > xs[i]) {
            test(0.5 * (xs[i] + xs[i + 1]));
        }
    }
    return {anyZero, anyPositive};
}

// The pieces of a TF of control points alone (sanitised: sorted, finite, clamped), when there
// are at most TfSegments::kMax - 1 points of magnitude <= 1e6 (so no float difference overflows).
bool piecesOf(const TransferFunction& tf, TfSegments& out) {
    const std::vector<TfPoint>& pts = tf.points;
    constexpr int kMax = TfSegments::kMax;
    if (!tf.objects.empty() || pts.size() > static_cast<std::size_t>(kMax - 1)) {
        return false;
    }
    for (const TfPoint& p : pts) {
        if (!(std::fabs(p.valueHu) <= 1e6f)) {
            return false;
        }
    }
    const int n = static_cast<int>(pts.size());
    out = TfSegments{};
    out.breaks = n;
    auto rgba = [](const TfPoint& p) { return vec4(p.colour, p.alpha); };
    for (int s = 0; s < kMax; ++s) {
        out.x[s] = s < n ? pts[static_cast<std::size_t>(s)].valueHu
                         : std::numeric_limits<float>::infinity();
        const bool inner = s > 0 && s < n;
        out.left[s] = inner ? pts[static_cast<std::size_t>(s - 1)].valueHu : 0.0f;
        out.width[s] = 0.0f;
        vec4 base(0.0f);
        vec4 slope(0.0f);
        if (inner) {
            const TfPoint& a = pts[static_cast<std::size_t>(s - 1)];
            const TfPoint& b = pts[static_cast<std::size_t>(s)];
            out.width[s] = b.valueHu - a.valueHu;
            base = rgba(a);
            const double w = static_cast<double>(b.valueHu) - static_cast<double>(a.valueHu);
            if (w > 0.0) {
                for (int ch = 0; ch < 4; ++ch) {
                    const double rise = static_cast<double>(rgba(b)[ch]) - base[ch];
                    slope[ch] = static_cast<float>(rise / w);
                }
            }
        } else if (n > 0) {
            // the constant ends; pieces past the last (never selected) repeat it
            base = rgba(pts[s == 0 ? 0 : static_cast<std::size_t>(n - 1)]);
        }
        for (int ch = 0; ch < 4; ++ch) {
            out.base[ch][s] = base[ch];
            out.slope[ch][s] = slope[ch];
        }
    }
    return true;
}

std::string fmt(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
}

}  // namespace

std::string_view toString(TfObjectKind k) {
    return k == TfObjectKind::Label ? "label" : "interval";
}

std::optional<TfObjectKind> tfObjectKindFromString(std::string_view s) {
    if (s == "interval") {
        return TfObjectKind::HuInterval;
    }
    if (s == "label") {
        return TfObjectKind::Label;
    }
    return std::nullopt;
}

std::string_view toString(OutsideObjects o) {
    return o == OutsideObjects::Transparent ? "transparent" : "base";
}

std::optional<OutsideObjects> outsideObjectsFromString(std::string_view s) {
    if (s == "base") {
        return OutsideObjects::BaseTf;
    }
    if (s == "transparent") {
        return OutsideObjects::Transparent;
    }
    return std::nullopt;
}

dvec4 TransferFunction::evaluate(double value) const {
    if (std::isnan(value)) {
        return dvec4(0.0);
    }
    // Enabled interval objects front to back: acc += remaining * w * object; remaining *= 1 - w.
    dvec4 acc(0.0);
    double remaining = 1.0;
    double disabledPass = 1.0;
    for (const TfObject& o : objects) {
        if (o.kind != TfObjectKind::HuInterval) {
            continue;
        }
        const double w = objectWeight(o, value);
        if (!(w > 0.0)) {
            continue;
        }
        if (o.enabled) {
            if (remaining > 0.0) {
                acc += (remaining * w) *
                       premul(dvec3(o.colour), clamp01(static_cast<double>(o.opacity)));
                remaining *= 1.0 - w;
            }
        } else {
            disabledPass *= 1.0 - w;
        }
    }
    if (remaining > 0.0) {
        const bool useBase = objects.empty() || outside == OutsideObjects::BaseTf;
        if (useBase && disabledPass > 0.0) {
            const dvec4 b = baseEval(points, value);
            acc += (remaining * disabledPass) * premul(dvec3(b), clamp01(b.w));
        }
    }
    return unpremultiply(acc);
}

dvec4 TransferFunction::evaluate(double value, int label) const {
    if (label >= 0) {
        bool disabledHit = false;
        for (const TfObject& o : objects) {
            if (o.kind == TfObjectKind::Label && o.label == label) {
                if (o.enabled) {
                    return unpremultiply(
                        premul(dvec3(o.colour), clamp01(static_cast<double>(o.opacity))));
                }
                disabledHit = true;
            }
        }
        if (disabledHit) {
            return dvec4(0.0);
        }
    }
    return evaluate(value);
}

bool TransferFunction::hasLabelObjects() const {
    return std::any_of(objects.begin(), objects.end(),
                       [](const TfObject& o) { return o.kind == TfObjectKind::Label; });
}

std::vector<ValueRange> TransferFunction::positiveOpacityRanges(bool includeLabels) const {
    const float fInf = std::numeric_limits<float>::infinity();
    if (includeLabels) {
        for (const TfObject& o : objects) {
            if (o.kind == TfObjectKind::Label && o.enabled && o.opacity > 0.0f) {
                return {ValueRange{-fInf, fInf}};
            }
        }
    }
    const std::vector<double> s = breakpoints(*this);
    if (s.empty()) {
        if (evaluate(0.0).w > 0.0) {
            return {ValueRange{-fInf, fInf}};
        }
        return {};
    }
    // Elements in order: piece (-inf, s0), point s0, piece (s0, s1), ..., point sn, (sn, inf).
    std::vector<std::pair<double, double>> ranges;  // closed, in double
    auto add = [&](double lo, double hi) {
        if (!ranges.empty() && ranges.back().second >= lo) {
            ranges.back().second = std::max(ranges.back().second, hi);
        } else {
            ranges.emplace_back(lo, hi);
        }
    };
    const double below = s.front() - std::max(1.0, std::abs(s.front()));
    if (evaluate(below).w > 0.0) {
        add(-kInf, s.front());
    }
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (evaluate(s[i]).w > 0.0) {
            add(s[i], s[i]);
        }
        if (i + 1 < s.size()) {
            if (evaluate(0.5 * (s[i] + s[i + 1])).w > 0.0) {
                add(s[i], s[i + 1]);
            }
        }
    }
    const double above = s.back() + std::max(1.0, std::abs(s.back()));
    if (evaluate(above).w > 0.0) {
        add(s.back(), kInf);
    }
    // To float, rounding outwards so the float ranges contain the exact ones.
    std::vector<ValueRange> out;
    for (const auto& [lo, hi] : ranges) {
        float flo = static_cast<float>(lo);
        float fhi = static_cast<float>(hi);
        if (static_cast<double>(flo) > lo) {
            flo = std::nextafter(flo, -fInf);
        }
        if (static_cast<double>(fhi) < hi) {
            fhi = std::nextafter(fhi, fInf);
        }
        if (!out.empty() && out.back().hi >= flo) {
            out.back().hi = std::max(out.back().hi, fhi);
        } else {
            out.push_back({flo, fhi});
        }
    }
    return out;
}

std::vector<std::string> TransferFunction::validate() const {
    std::vector<std::string> errors;
    auto inUnit = [](float x) { return x >= 0.0f && x <= 1.0f; };
    if (!(hRefMm > 0.0f) || !std::isfinite(hRefMm)) {
        errors.push_back("hRefMm: expected a finite number > 0, got " + fmt(hRefMm));
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
        const TfPoint& p = points[i];
        const std::string at = "points[" + std::to_string(i) + "]";
        if (!std::isfinite(p.valueHu)) {
            errors.push_back(at + ".valueHu: expected a finite number, got " + fmt(p.valueHu));
        } else if (i > 0 && std::isfinite(points[i - 1].valueHu) &&
                   p.valueHu < points[i - 1].valueHu) {
            errors.push_back(at + ".valueHu: expected >= the previous point's " +
                             fmt(points[i - 1].valueHu) + ", got " + fmt(p.valueHu));
        }
        if (!inUnit(p.alpha)) {
            errors.push_back(at + ".alpha: expected a number in [0, 1], got " + fmt(p.alpha));
        }
        for (int c = 0; c < 3; ++c) {
            if (!inUnit(p.colour[c])) {
                errors.push_back(at + ".colour[" + std::to_string(c) +
                                 "]: expected a number in [0, 1], got " + fmt(p.colour[c]));
            }
        }
    }
    for (std::size_t i = 0; i < objects.size(); ++i) {
        const TfObject& o = objects[i];
        const std::string at = "objects[" + std::to_string(i) + "]";
        if (o.kind == TfObjectKind::HuInterval) {
            if (!std::isfinite(o.loHu)) {
                errors.push_back(at + ".loHu: expected a finite number, got " + fmt(o.loHu));
            }
            if (!std::isfinite(o.hiHu)) {
                errors.push_back(at + ".hiHu: expected a finite number, got " + fmt(o.hiHu));
            }
            if (std::isfinite(o.loHu) && std::isfinite(o.hiHu) && o.hiHu < o.loHu) {
                errors.push_back(at + ".hiHu: expected >= loHu (" + fmt(o.loHu) + "), got " +
                                 fmt(o.hiHu));
            }
            if (!(o.softEdgeHu >= 0.0f) || !std::isfinite(o.softEdgeHu)) {
                errors.push_back(at + ".softEdgeHu: expected a finite number >= 0, got " +
                                 fmt(o.softEdgeHu));
            }
        } else if (o.label < 0 || o.label > kMaxLabel) {
            errors.push_back(at + ".label: expected an integer in [0, " +
                             std::to_string(kMaxLabel) + "], got " + std::to_string(o.label));
        }
        if (!inUnit(o.opacity)) {
            errors.push_back(at + ".opacity: expected a number in [0, 1], got " + fmt(o.opacity));
        }
        for (int c = 0; c < 3; ++c) {
            if (!inUnit(o.colour[c])) {
                errors.push_back(at + ".colour[" + std::to_string(c) +
                                 "]: expected a number in [0, 1], got " + fmt(o.colour[c]));
            }
        }
    }
    return errors;
}

// ---- LUT ----

TfLut::TfLut() : m_entries(2, vec4(0.0f)), m_state(1, CellState::AllZero), m_state32(1, 0) {}

TfLut::TfLut(const TransferFunction& tf, int cells, bool pieces) : m_tf(sanitised(tf)) {
    m_hasSegments = pieces && piecesOf(m_tf, m_segments);
    const int n = std::max(cells, 4);
    const std::vector<double> bps = breakpoints(m_tf);
    double minB = 0.0;
    double maxB = 1.0;
    if (!bps.empty()) {
        minB = bps.front();
        maxB = bps.back();
        if (!(maxB > minB)) {
            maxB = minB + 1.0;
        }
    }
    // One padding cell on each side: the ends lie in the constant regions of the TF. The float
    // grid start is rounded DOWN (to-nearest may land on the first breakpoint when the step is
    // below a float ulp, e.g. a step TF with two points at one value: the front entry, returned
    // for every value below, would then be the TF above its jump) and kept finite; the step is
    // recomputed from it and its float reciprocal rounded down, so the grid still ends above maxB.
    const float fMax = std::numeric_limits<float>::max();
    const double lo0 = minB - (maxB - minB) / static_cast<double>(n - 2);
    float loF32 = static_cast<float>(std::fmax(lo0, -static_cast<double>(fMax)));
    while (static_cast<double>(loF32) > lo0 && loF32 > -fMax) {
        loF32 = std::nextafter(loF32, -fMax);
    }
    const double step = (maxB - static_cast<double>(loF32)) / static_cast<double>(n - 1);
    float inv32 = static_cast<float>(std::fmin(1.0 / step, static_cast<double>(fMax)));
    while (static_cast<double>(inv32) > 1.0 / step && inv32 > 0.0f) {
        inv32 = std::nextafter(inv32, 0.0f);
    }
    m_lo = loF32;
    m_invStep = inv32;
    m_hi = static_cast<float>(
        std::fmin(static_cast<double>(loF32) + static_cast<double>(n) / static_cast<double>(inv32),
                  static_cast<double>(fMax)));
    m_cellsF = static_cast<float>(n);
    m_exactOnly = !(static_cast<double>(m_hi) - static_cast<double>(m_lo) < 0.5 * fMax);
    // The grid the float lookup actually uses (m_lo rounded to float).
    const double loF = static_cast<double>(m_lo);
    const double stepF = 1.0 / static_cast<double>(m_invStep);
    m_entries.resize(static_cast<std::size_t>(n) + 1);
    for (int i = 0; i <= n; ++i) {
        m_entries[static_cast<std::size_t>(i)] = vec4(m_tf.evaluate(loF + stepF * i));
    }
    m_state.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        const double x0 = loF + stepF * i - 0.25 * stepF;
        const double x1 = loF + stepF * (i + 1) + 0.25 * stepF;
        const auto [anyZero, anyPositive] = alphaSigns(m_tf, bps, x0, x1);
        // A breakpoint inside the cell is a kink the linear interpolation of its two entries
        // misses (up to 0.005 in alpha on a 20 HU object edge, measured): evaluate it exactly.
        const auto next = std::upper_bound(bps.begin(), bps.end(), x0);
        const bool kink = next != bps.end() && *next < x1;
        m_state[static_cast<std::size_t>(i)] = !anyPositive        ? CellState::AllZero
                                               : !anyZero && !kink ? CellState::Positive
                                                                   : CellState::Mixed;
    }
    m_state32.resize(m_state.size());
    for (std::size_t i = 0; i < m_state.size(); ++i) {
        m_state32[i] = static_cast<std::int32_t>(m_state[i]);
    }
    // Beyond the padded grid the TF is constant, so the end entries are exact there.
    int maxLabel = -1;
    for (const TfObject& o : m_tf.objects) {
        if (o.kind == TfObjectKind::Label && o.label >= 0 &&
            o.label <= TransferFunction::kMaxLabel) {
            maxLabel = std::max(maxLabel, o.label);
        }
    }
    if (maxLabel >= 0) {
        const auto count = static_cast<std::size_t>(maxLabel) + 1;
        m_labelHas.assign(count, 0);
        m_labelRgba.assign(count, vec4(0.0f));
        // evaluate(v, label) defines the rule (first enabled object, else a disabled one gives
        // 0); a label's result does not depend on the value.
        for (const TfObject& o : m_tf.objects) {
            if (o.kind == TfObjectKind::Label && o.label >= 0 && o.label <= maxLabel) {
                const auto l = static_cast<std::size_t>(o.label);
                m_labelHas[l] = 1;
                m_labelRgba[l] = vec4(m_tf.evaluate(0.0, o.label));
            }
        }
    }
    m_positive = m_tf.positiveOpacityRanges(true);
}

bool TfLut::transparentOver(float lo, float hi) const {
    if (std::isnan(lo) || std::isnan(hi)) {
        return false;
    }
    for (const ValueRange& r : m_positive) {
        if (r.lo <= hi && r.hi >= lo) {
            return false;
        }
    }
    return true;
}

// ---- Presets ----

TransferFunction tfPresetSoftTissue() {
    TransferFunction tf;
    tf.name = "ct-soft-tissue";
    tf.points = {
        {-1024.0f, vec3(0.0f), 0.0f},
        {-120.0f, vec3(0.55f, 0.35f, 0.25f), 0.0f},
        {-20.0f, vec3(0.75f, 0.45f, 0.35f), 0.02f},
        {60.0f, vec3(0.85f, 0.55f, 0.45f), 0.06f},
        {200.0f, vec3(0.95f, 0.80f, 0.70f), 0.10f},
        {3071.0f, vec3(1.0f), 0.10f},
    };
    return tf;
}

TransferFunction tfPresetContrastVessels() {
    TransferFunction tf;
    tf.name = "ct-vessels-contrast";
    tf.points = {
        {-1024.0f, vec3(0.0f), 0.0f},
        {120.0f, vec3(0.60f, 0.05f, 0.05f), 0.0f},
        {180.0f, vec3(0.85f, 0.15f, 0.10f), 0.25f},
        {300.0f, vec3(1.0f, 0.35f, 0.25f), 0.60f},
        {450.0f, vec3(1.0f, 0.85f, 0.75f), 0.0f},
        {3071.0f, vec3(1.0f), 0.0f},
    };
    return tf;
}

TransferFunction tfPresetBone() {
    TransferFunction tf;
    tf.name = "ct-bone";
    tf.points = {
        {-1024.0f, vec3(0.0f), 0.0f},
        {180.0f, vec3(0.70f, 0.60f, 0.45f), 0.0f},
        {400.0f, vec3(0.90f, 0.85f, 0.70f), 0.35f},
        {1000.0f, vec3(1.0f, 1.0f, 0.95f), 0.90f},
        {3071.0f, vec3(1.0f), 0.90f},
    };
    return tf;
}

TransferFunction tfPresetAnchorVtk() {
    // VTK's separate colour and opacity functions merged onto the union of their knots: both are
    // piecewise linear, so sampling each at the other's knots reproduces it exactly.
    TransferFunction tf;
    tf.name = "anchor-vtk";
    tf.hRefMm = 1.0f;
    tf.points = {
        {-1024.0f, vec3(0.0f), 0.0f},
        {100.0f, vec3(0.55f, 0.15f, 0.10f), 0.0f},
        {200.0f, vec3(0.90f, 0.45f, 0.30f), 0.4f},
        {300.0f, vec3(1.00f, 0.85f, 0.70f), 0.8f},
        {700.0f, vec3(1.00f, 1.00f, 0.95f), 0.8f},
        {3071.0f, vec3(1.0f), 0.8f},
    };
    return tf;
}

}  // namespace focal
