// Writers for `focal bench` (CSV, Markdown, SVG) and the convergence study (see bench_report.h).
// METHOD §4 (error metrics), §8 (order over h = s_min * {2, 1, 1/2, 1/4, 1/8}).
// Choices: SVG axes are log10 with decade ticks; the closed forms are evaluated in double.
#include "app/cli/bench_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include "renderer/cpu/cpu_renderer.h"
#include "renderer/synthetic/analytic_volumes.h"

namespace focal::cli {
namespace {

std::string num(double v, const char* fmt = "%.6g") {
    if (std::isnan(v)) {
        return "";
    }
    if (std::isinf(v)) {
        return v > 0 ? "inf" : "-inf";
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, v);
    return buf;
}

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                          "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"};

// A CSV field: quoted (with doubled quotes) when it holds a comma or a quote.
std::string csvField(const std::string& s) {
    if (s.find_first_of(",\"") == std::string::npos) {
        return s;
    }
    std::string o = "\"";
    for (char c : s) {
        o += c == '"' ? std::string("\"\"") : std::string(1, c);
    }
    return o + "\"";
}

std::string xmlEscape(const std::string& s) {
    std::string o;
    for (char c : s) {
        switch (c) {
            case '<':
                o += "&lt;";
                break;
            case '>':
                o += "&gt;";
                break;
            case '&':
                o += "&amp;";
                break;
            case '"':
                o += "&quot;";
                break;
            default:
                o += c;
        }
    }
    return o;
}

}  // namespace

void markPareto(std::vector<BenchPoint>& points) {
    for (BenchPoint& p : points) {
        p.pareto = true;
        for (const BenchPoint& q : points) {
            if (&p == &q || q.preset != p.preset) {
                continue;
            }
            const bool noWorse = q.frameMs <= p.frameMs && q.rmse <= p.rmse;
            const bool better = q.frameMs < p.frameMs || q.rmse < p.rmse;
            if (noWorse && better) {
                p.pareto = false;
                break;
            }
        }
    }
}

std::string benchCsv(const std::vector<BenchPoint>& points) {
    std::ostringstream o;
    o << "volume,preset,mode,sweep,value,step_mm,step_voxels,termination_eps,skipping,jitter,"
         "threads,width,height,gradient_operator,precision,backend,frame_ms,rmse,max_abs,psnr_db,"
         "ssim,"
         "alpha_rmse,alpha_max_abs,cells_sampled,pareto,is_default\n";
    for (const BenchPoint& p : points) {
        o << csvField(p.volume) << ',' << csvField(p.preset) << ',' << csvField(p.mode) << ','
          << csvField(p.sweep) << ',' << csvField(p.value) << ',' << num(p.stepMm) << ','
          << num(p.stepVoxels) << ',' << num(p.terminationEps) << ',' << (p.skipping ? 1 : 0) << ','
          << (p.jitter ? 1 : 0) << ',' << p.threads << ',' << p.width << ',' << p.height << ','
          << p.gradientOperator << ',' << p.precision << ',' << p.backend << ',' << num(p.frameMs)
          << ',' << num(p.rmse, "%.6e") << ',' << num(p.maxAbs, "%.6e") << ',' << num(p.psnrDb)
          << ',' << num(p.ssim) << ',' << num(p.alphaRmse, "%.6e") << ','
          << num(p.alphaMaxAbs, "%.6e") << ',' << p.cellsSampled << ',' << (p.pareto ? 1 : 0) << ','
          << (p.isDefault ? 1 : 0) << '\n';
    }
    return o.str();
}

std::string benchMarkdown(const std::vector<BenchPoint>& points) {
    std::ostringstream o;
    o << "| preset | sweep | value | h mm | h vox | e | skip | jitter | threads | size | op | "
         "prec | backend | frame ms | RMSE | max | PSNR dB | SSIM | alpha RMSE | Pareto |\n";
    o << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const BenchPoint& p : points) {
        o << "| " << p.preset << " | " << p.sweep << (p.isDefault ? " (default)" : "") << " | "
          << p.value << " | " << num(p.stepMm, "%.4g") << " | " << num(p.stepVoxels, "%.4g")
          << " | " << num(p.terminationEps, "%.3g") << " | " << (p.skipping ? "on" : "off") << " | "
          << (p.jitter ? "on" : "off") << " | " << p.threads << " | " << p.width << "x" << p.height
          << " | " << p.gradientOperator << " | " << p.precision << " | " << p.backend << " | "
          << num(p.frameMs, "%.1f") << " | " << num(p.rmse, "%.2e") << " | "
          << num(p.maxAbs, "%.2e") << " | " << num(p.psnrDb, "%.1f") << " | " << num(p.ssim, "%.4f")
          << " | " << num(p.alphaRmse, "%.2e") << " | " << (p.pareto ? "**yes**" : "") << " |\n";
    }
    return o.str();
}

std::string benchSvg(const std::vector<BenchPoint>& points, const std::string& title) {
    const double W = 900, H = 600, left = 80, right = 220, top = 40, bottom = 60;
    double xLo = std::numeric_limits<double>::infinity(), xHi = 0.0;
    double yLo = std::numeric_limits<double>::infinity(), yHi = 0.0;
    for (const BenchPoint& p : points) {
        if (p.frameMs > 0.0) {
            xLo = std::min(xLo, p.frameMs);
            xHi = std::max(xHi, p.frameMs);
        }
        if (p.rmse > 0.0) {
            yLo = std::min(yLo, p.rmse);
            yHi = std::max(yHi, p.rmse);
        }
    }
    if (!(xHi > 0.0)) {
        xLo = 1.0;
        xHi = 10.0;
    }
    if (!(yHi > 0.0)) {
        yLo = 1e-4;
        yHi = 1e-2;
    }
    yLo = std::min(yLo, 1.0 / 255.0);
    yHi = std::max(yHi, 1.0 / 255.0);
    const double lx0 = std::floor(std::log10(xLo)), lx1 = std::ceil(std::log10(xHi) + 1e-9);
    const double ly0 = std::floor(std::log10(yLo)), ly1 = std::ceil(std::log10(yHi) + 1e-9);
    const double pw = W - left - right, ph = H - top - bottom;
    auto X = [&](double ms) {
        return left + (std::log10(ms) - lx0) / std::max(1.0, lx1 - lx0) * pw;
    };
    auto Y = [&](double e) {
        if (!(e > 0.0)) {
            return top + ph;
        }
        return top + ph - (std::log10(e) - ly0) / std::max(1.0, ly1 - ly0) * ph;
    };
    std::ostringstream o;
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
    o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    o << "<text x=\"" << left << "\" y=\"24\" font-size=\"15\">" << xmlEscape(title) << "</text>\n";
    for (double d = lx0; d <= lx1 + 1e-9; d += 1.0) {
        const double x = X(std::pow(10.0, d));
        o << "<line x1=\"" << x << "\" y1=\"" << top << "\" x2=\"" << x << "\" y2=\"" << top + ph
          << "\" stroke=\"#ddd\"/>\n";
        o << "<text x=\"" << x << "\" y=\"" << top + ph + 18 << "\" text-anchor=\"middle\">"
          << num(std::pow(10.0, d)) << "</text>\n";
    }
    for (double d = ly0; d <= ly1 + 1e-9; d += 1.0) {
        const double y = Y(std::pow(10.0, d));
        o << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << left + pw << "\" y2=\"" << y
          << "\" stroke=\"#ddd\"/>\n";
        o << "<text x=\"" << left - 6 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">1e"
          << static_cast<int>(d) << "</text>\n";
    }
    const double yT = Y(1.0 / 255.0);
    o << "<line x1=\"" << left << "\" y1=\"" << yT << "\" x2=\"" << left + pw << "\" y2=\"" << yT
      << "\" stroke=\"#888\" stroke-dasharray=\"6,4\"/>\n";
    o << "<text x=\"" << left + pw - 4 << "\" y=\"" << yT - 4
      << "\" text-anchor=\"end\" fill=\"#666\">RMSE 1/255</text>\n";
    o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
      << "\" fill=\"none\" stroke=\"black\"/>\n";
    o << "<text x=\"" << left + pw / 2 << "\" y=\"" << H - 18
      << "\" text-anchor=\"middle\">frame time (ms, median, log)</text>\n";
    o << "<text transform=\"translate(20," << top + ph / 2
      << ") rotate(-90)\" text-anchor=\"middle\">RMSE vs reference (covered pixels, log)</text>\n";
    std::vector<std::string> presets;
    for (const BenchPoint& p : points) {
        if (std::find(presets.begin(), presets.end(), p.preset) == presets.end()) {
            presets.push_back(p.preset);
        }
    }
    for (std::size_t m = 0; m < presets.size(); ++m) {
        const char* colour = kPalette[m % (sizeof kPalette / sizeof kPalette[0])];
        std::vector<const BenchPoint*> mine;
        std::vector<const BenchPoint*> front;
        for (const BenchPoint& p : points) {
            if (p.preset == presets[m] && p.frameMs > 0.0) {
                mine.push_back(&p);
                if (p.pareto) {
                    front.push_back(&p);
                }
            }
        }
        // The step sweep is the curve of the mode; the Pareto front is a thick line.
        std::vector<const BenchPoint*> curve;
        for (const BenchPoint* p : mine) {
            if (p->sweep == "step") {
                curve.push_back(p);
            }
        }
        auto byMs = [](const BenchPoint* a, const BenchPoint* b) {
            return a->frameMs < b->frameMs;
        };
        std::sort(curve.begin(), curve.end(), byMs);
        std::sort(front.begin(), front.end(), byMs);
        auto polyline = [&](const std::vector<const BenchPoint*>& pts, const char* style) {
            if (pts.size() < 2) {
                return;
            }
            o << "<polyline fill=\"none\" stroke=\"" << colour << "\" " << style << " points=\"";
            for (const BenchPoint* p : pts) {
                o << X(p->frameMs) << "," << Y(p->rmse) << " ";
            }
            o << "\"/>\n";
        };
        polyline(curve, "stroke-width=\"1\" stroke-dasharray=\"3,3\"");
        polyline(front, "stroke-width=\"2.5\"");
        for (const BenchPoint* p : mine) {
            o << "<circle cx=\"" << X(p->frameMs) << "\" cy=\"" << Y(p->rmse) << "\" r=\""
              << (p->pareto ? 5 : 3) << "\" fill=\"" << colour << "\""
              << (p->pareto ? " stroke=\"black\" stroke-width=\"1.5\"" : "") << "><title>"
              << xmlEscape(p->preset + " " + p->sweep + "=" + p->value) << ": "
              << num(p->frameMs, "%.1f") << " ms, rmse " << num(p->rmse, "%.2e")
              << "</title></circle>\n";
            if (p->isDefault) {
                o << "<rect x=\"" << X(p->frameMs) - 7 << "\" y=\"" << Y(p->rmse) - 7
                  << "\" width=\"14\" height=\"14\" fill=\"none\" stroke=\"" << colour
                  << "\" stroke-width=\"2\"/>\n";
            }
        }
        const double ly = top + 10 + 20.0 * static_cast<double>(m);
        o << "<circle cx=\"" << W - right + 20 << "\" cy=\"" << ly << "\" r=\"5\" fill=\"" << colour
          << "\"/><text x=\"" << W - right + 32 << "\" y=\"" << ly + 4 << "\">"
          << xmlEscape(presets[m]) << "</text>\n";
    }
    const double ly = top + 10 + 20.0 * static_cast<double>(presets.size()) + 10;
    o << "<text x=\"" << W - right + 10 << "\" y=\"" << ly + 4
      << "\">ringed + thick line: Pareto</text>\n";
    o << "<text x=\"" << W - right + 10 << "\" y=\"" << ly + 22
      << "\">square: default setting</text>\n";
    o << "<text x=\"" << W - right + 10 << "\" y=\"" << ly + 40 << "\">dashed: step sweep</text>\n";
    o << "</svg>\n";
    return o.str();
}

const char* toString(ConvergenceScene s) {
    switch (s) {
        case ConvergenceScene::ConstantMedium:
            return "constant-medium";
        case ConvergenceScene::LinearRampExtinction:
            return "linear-ramp-extinction";
    }
    return "?";
}

double fitOrder(const std::vector<double>& steps, const std::vector<double>& errors) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (std::size_t i = 0; i < steps.size() && i < errors.size(); ++i) {
        if (errors[i] > 0.0 && steps[i] > 0.0) {
            const double x = std::log(steps[i]);
            const double y = std::log(errors[i]);
            sx += x;
            sy += y;
            sxx += x * x;
            sxy += x * y;
            ++n;
        }
    }
    if (n < 2) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    const double d = n * sxx - sx * sx;
    return d != 0.0 ? (n * sxy - sx * sy) / d : std::numeric_limits<double>::quiet_NaN();
}

ConvergenceResult runConvergence(ConvergenceScene scene, bool doublePrecision,
                                 const std::vector<double>& stepsVoxels, int rays) {
    // A 16 x 4 x 4 volume at 1 mm; the rays run along +x through the middle of the y, z range,
    // so the path through the box [-0.5, 15.5] is exactly 16 mm.
    constexpr int kN = 16;
    const VolumeGeometry g = synthetic::centredGeometry(ivec3(kN, 4, 4), dvec3(1.0));
    TransferFunction tf;
    tf.name = toString(scene);
    VolumePtr volume;
    double exactIntegral = 0.0;  // integral of sigma along the ray, 1/mm * mm
    if (scene == ConvergenceScene::ConstantMedium) {
        volume = synthetic::makeConstant(g, 100.0f);
        tf.hRefMm = 1.0f;
        tf.points = {{0.0f, vec3(1.0f), 0.3f}, {200.0f, vec3(1.0f), 0.3f}};
        exactIntegral = -std::log(1.0 - static_cast<double>(0.3f)) * kN;
    } else {
        // f = index x (clamped to [0, 15] beyond the centres); alpha_tf = 0.6 f / 15; h_ref 5 mm.
        volume = synthetic::makeRamp(g, dvec3(1.0, 0.0, 0.0), 0.0);
        tf.hRefMm = 5.0f;
        const float aTop = 0.6f;
        tf.points = {{0.0f, vec3(1.0f), 0.0f}, {15.0f, vec3(1.0f), aTop}};
        const double b = static_cast<double>(aTop) / 15.0;
        const double u1 = 1.0 - static_cast<double>(aTop);
        const double ramp = (1.0 - (u1 - u1 * std::log(u1))) / b;  // x in [0, 15]
        const double tail = -std::log(u1) * 0.5;                   // x in [15, 15.5]
        exactIntegral = (ramp + tail) / static_cast<double>(tf.hRefMm);
    }
    ConvergenceResult r;
    r.scene = scene;
    r.doublePrecision = doublePrecision;
    r.exactAlpha = -std::expm1(-exactIntegral);
    RenderSettings s;
    s.context.mode = ContextMode::Dvr;
    s.context.shading = false;
    s.focal.enabled = false;
    s.sampling.jitter = true;
    s.sampling.earlyTerminationEps = 0.0f;
    s.sampling.reference = false;
    s.skip.bricks = false;
    const Camera camera;
    const TfLut lut(tf);
    RenderInputs in;
    in.volume = volume.get();
    in.camera = &camera;
    in.contextTf = &tf;
    in.contextLut = &lut;
    DRay ray;
    ray.origin = volume->worldFromIndex(dvec3(-5.0, 1.5, 1.5));
    ray.direction = dvec3(1.0, 0.0, 0.0);
    CpuRenderer renderer;
    const double smin = volume->minSpacingMm();
    for (double hv : stepsVoxels) {
        s.sampling.stepMm = static_cast<float>(hv * smin);
        double sum = 0.0;
        for (int k = 0; k < rays; ++k) {
            const double jitter = (k + 0.5) / rays;
            const auto res = renderer.traceRay(in, s, ray, jitter, doublePrecision);
            // Colour is white, so r = alpha exactly in exact arithmetic: take the worse.
            sum += std::max(std::abs(res.colour.a - r.exactAlpha),
                            std::abs(res.colour.r - r.exactAlpha));
        }
        r.stepsVoxels.push_back(hv);
        r.errors.push_back(sum / rays);
    }
    r.fittedOrder = fitOrder(r.stepsVoxels, r.errors);
    return r;
}

std::string convergenceMarkdown(const std::vector<ConvergenceResult>& results) {
    std::ostringstream o;
    o << "| scene | precision | exact alpha |";
    if (!results.empty()) {
        for (double h : results.front().stepsVoxels) {
            o << " err h=" << num(h, "%.4g") << " vox |";
        }
    }
    o << " fitted order |\n|---|---|---|";
    if (!results.empty()) {
        for (std::size_t i = 0; i < results.front().stepsVoxels.size(); ++i) {
            o << "---|";
        }
    }
    o << "---|\n";
    for (const ConvergenceResult& r : results) {
        o << "| " << toString(r.scene) << " | " << (r.doublePrecision ? "double" : "float") << " | "
          << num(r.exactAlpha, "%.9f") << " |";
        for (double e : r.errors) {
            o << " " << num(e, "%.2e") << " |";
        }
        const double worst =
            r.errors.empty() ? 0.0 : *std::max_element(r.errors.begin(), r.errors.end());
        // Errors at the rounding level have no order: say so rather than fit noise.
        o << " "
          << (std::isnan(r.fittedOrder) || worst < 1e-6
                  ? "(exact to rounding: max " + num(worst, "%.1e") + ")"
                  : num(r.fittedOrder, "%.3f"))
          << " |\n";
    }
    return o.str();
}

}  // namespace focal::cli
