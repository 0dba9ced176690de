// `focal bench VOLUME... [--presets P,...] --out DIR [--quick] [--doc FILE]`: sweeps what trades
// time for error and measures both against the reference mode (METHOD §4), plus the convergence
// study (§8) and float vs double. Choices: median frame time over views x repeats after one
// warm-up frame per view; views = the preset's camera orbited by 40 deg steps; one-factor sweeps.
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/cli/backend.h"
#include "app/cli/bench_report.h"
#include "app/cli/cli_common.h"
#include "app/cli/command_options.h"
#include "app/core/preset_lookup.h"
#include "io/preset_io.h"
#include "renderer/cpu/cpu_renderer.h"
#include "renderer/eval/image_metrics.h"
#include "renderer/features/brick_grid.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/focal/focal_footprint.h"

namespace focal::cli {
namespace {

namespace fs = std::filesystem;

constexpr double kRmseTarget = 1.0 / 255.0;

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

struct Features {
    FeatureVolumesPtr features;
    BrickGrid bricks;
};

// Everything one preset needs on one volume; features cached per gradient operator.
class Scene {
public:
    Scene(const VolumePtr& volume, const io::Preset& preset, int width, int height, int views)
        : m_volume(volume),
          m_preset(preset),
          m_contextLut(preset.contextTf),
          m_focalLut(preset.focalTf) {
        const Camera base = io::resolveCamera(preset, *volume, static_cast<double>(width) / height);
        for (int v = 0; v < views; ++v) {
            m_cameras.push_back(orbit(base, glm::radians(40.0 * v), 0.0));
        }
        if (preset.focalShape) {
            m_shape = io::resolveFocalShape(*preset.focalShape, *volume);
        }
    }

    const Features& features(GradientOperator op, const RenderSettings& s) {
        auto it = m_features.find(op);
        if (it == m_features.end()) {
            FeatureSettings fs;
            fs.gradientOperator = op;
            FeatureRequest req = requiredFeatures(s);
            req.gradient = req.gradient || requiredFeatures(m_preset.settings).gradient;
            req.mask = req.mask || requiredFeatures(m_preset.settings).mask;
            Features f;
            f.features = FeatureVolumes::build(m_volume, fs, req);
            f.bricks = BrickGrid::build(*m_volume, f.features.get(), s.skip.brickSize);
            it = m_features.emplace(op, std::move(f)).first;
        }
        return it->second;
    }

    RenderInputs inputs(std::size_t view, const Features& f, bool skip) const {
        RenderInputs in;
        in.volume = m_volume.get();
        in.camera = &m_cameras[view];
        in.features = f.features.get();
        in.bricks = skip && !f.bricks.empty() ? &f.bricks : nullptr;
        in.contextTf = &m_preset.contextTf;
        in.focalTf = &m_preset.focalTf;
        in.contextLut = &m_contextLut;
        in.focalLut = &m_focalLut;
        in.focalShape = m_shape ? &*m_shape : nullptr;
        return in;
    }

    std::size_t views() const { return m_cameras.size(); }
    const Camera& camera(std::size_t v) const { return m_cameras[v]; }
    const io::Preset& preset() const { return m_preset; }
    const Volume& volume() const { return *m_volume; }

private:
    VolumePtr m_volume;
    io::Preset m_preset;
    TfLut m_contextLut;
    TfLut m_focalLut;
    std::vector<Camera> m_cameras;
    std::optional<FocalShape> m_shape;
    std::map<GradientOperator, Features> m_features;
};

struct Variant {
    std::string sweep;
    std::string value;
    RenderSettings settings;
    GradientOperator op = GradientOperator::ZuckerHummel;
    int threads = 0;  // 0: all
    int width = 0;
    int height = 0;
    bool doublePath = false;  // CpuRenderer::traceRay(doublePrecision) per pixel
    bool isDefault = false;
    bool gl = false;  // drawn by the GL backend
};

// The double path at the settings' step for every pixel (jitter must be off: traceRay takes the
// jitter explicitly and we pass 0), rows in parallel; then the focal outline, which traceRay does
// not draw, over it as render() draws it (the same rim, the same float blend), so that the double
// row shows the same picture: without it each rim pixel counted as a float-vs-double error of ~1
// (paper-fig4/5/7: 250/255).
Image renderDouble(const CpuRenderer& r, const RenderInputs& in, const RenderSettings& s, int w,
                   int h) {
    Image img(w, h);
    const CameraFrame cf = cameraFrame(*in.camera, w, h);
    tbb::parallel_for(0, h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            const auto res = r.traceRay(in, s, cf.rayD(x, y), 0.0, true);
            img.at(x, y) = vec4(static_cast<float>(res.colour.r), static_cast<float>(res.colour.g),
                                static_cast<float>(res.colour.b), static_cast<float>(res.colour.a));
        }
    });
    RenderSettings v = s;
    v.validate();
    const FocalShape* shape = CpuRenderer::activeShape(in, v);
    const int radius = outlineRadiusPx(v.focal.outlineWidthPx);
    if (shape != nullptr && radius > 0) {
        const PixelMask rim = outlineRim(focalFootprint(shape, *in.camera, w, h, radius), w, h,
                                         v.focal.outlineWidthPx);
        const float a = outlineOpacity(v.focal.outlineWidthPx);
        const vec3 c = v.focal.outlineColour;
        const vec4 o(a * c.x, a * c.y, a * c.z, a);
        const float keep = 1.0f - o.w;
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                if (rim.test(x, y)) {
                    const vec4 p = img.at(x, y);
                    img.at(x, y) = vec4(o.x + keep * p.x, o.y + keep * p.y, o.z + keep * p.z,
                                        std::fmin(o.w + keep * p.w, 1.0f));
                }
            }
        }
    }
    return img;
}

struct Measured {
    std::vector<Image> images;  // one per view (the last timed frame)
    double medianMs = 0.0;
    std::uint64_t cells = 0;
};

Measured measure(Scene& sc, const Variant& v, int repeat, Renderer* gl = nullptr) {
    Measured m;
    const Features& f = sc.features(v.op, v.settings);
    CpuRenderer renderer;
    std::vector<double> times;
    auto body = [&] {
        for (std::size_t view = 0; view < sc.views(); ++view) {
            const RenderInputs in = sc.inputs(view, f, v.settings.skip.bricks);
            Image img(v.width, v.height);
            for (int i = 0; i <= repeat; ++i) {  // i == 0: warm-up, not timed
                FrameStats st;
                const auto t0 = std::chrono::steady_clock::now();
                if (v.doublePath) {
                    img = renderDouble(renderer, in, v.settings, v.width, v.height);
                } else if (v.gl && gl != nullptr) {
                    gl->render(in, v.settings, PixelRegion::whole(), img, st);
                } else {
                    renderer.render(in, v.settings, img, st);
                }
                const double ms =
                    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                        .count();
                if (i > 0) {
                    times.push_back(v.doublePath ? ms : st.frameMs);
                }
                if (view == 0) {
                    m.cells = st.counters.cellsSampled;
                }
                if (v.settings.sampling.reference) {
                    break;  // the reference is rendered once: it is the truth, not a timing
                }
            }
            m.images.push_back(std::move(img));
        }
    };
    if (v.threads > 0) {
        tbb::task_arena arena(v.threads);
        arena.execute(body);
    } else {
        body();
    }
    std::sort(times.begin(), times.end());
    m.medianMs = times.empty() ? 0.0 : times[times.size() / 2];
    return m;
}

std::string modeName(const io::Preset& p) {
    std::string m(toString(p.settings.context.mode));
    if (p.focalShape && p.settings.focal.enabled) {
        m += "+focal-" + std::string(toString(p.settings.focal.mode));
    }
    return m;
}

std::vector<Variant> variants(const Scene& sc, int w, int h, bool quick,
                              const std::string& backend) {
    const RenderSettings s0 = sc.preset().settings;
    const double smin = sc.volume().minSpacingMm();
    std::vector<Variant> out;
    auto add = [&](const std::string& sweep, const std::string& value, const RenderSettings& s) {
        Variant v;
        v.sweep = sweep;
        v.value = value;
        v.settings = s;
        v.width = w;
        v.height = h;
        out.push_back(v);
        return &out.back();
    };
    add("default", "preset", s0)->isDefault = true;
    for (double f : {0.125, 0.25, 0.5, 1.0, 2.0}) {
        RenderSettings s = s0;
        s.sampling.stepMm = static_cast<float>(smin * f);
        s.sampling.stepAuto = false;  // the swept h, not the preset's "auto"
        add("step", fmt("%g", f) + " vox", s);
    }
    for (double e : {0.0, 1.0 / 255.0, 4.0 / 255.0, 16.0 / 255.0}) {
        RenderSettings s = s0;
        s.sampling.earlyTerminationEps = static_cast<float>(e);
        add("termination", fmt("%.4g", e * 255.0) + "/255", s);
    }
    {
        RenderSettings s = s0;
        s.skip.bricks = !s0.skip.bricks;
        add("skipping", s.skip.bricks ? "on" : "off", s);
    }
    {
        RenderSettings s = s0;
        s.sampling.jitter = !s0.sampling.jitter;
        add("jitter", s.sampling.jitter ? "on" : "off", s);
    }
    const FeatureRequest req = requiredFeatures(s0);
    if (req.gradient || req.mask) {
        for (GradientOperator op : {GradientOperator::Central, GradientOperator::Sobel}) {
            Variant* v = add("gradient", toString(op), s0);
            v->op = op;
        }
    }
    {
        const int hw = static_cast<int>(std::thread::hardware_concurrency());
        for (int t : {1, std::max(2, hw)}) {
            add("threads", std::to_string(t), s0)->threads = t;
        }
    }
    if (!quick) {
        Variant* v = add("size", std::to_string(w / 2) + "x" + std::to_string(h / 2), s0);
        v->width = std::max(1, w / 2);
        v->height = std::max(1, h / 2);
    }
    {
        RenderSettings s = s0;
        s.sampling.jitter = false;
        add("precision", "float jitter-off", s);
        add("precision", "double jitter-off", s)->doublePath = true;
    }
    if (backend != "cpu") {
        // The GL backend's rows: the preset and the step sweep, beside the CPU's (or instead).
        std::vector<Variant> glRows;
        for (const Variant& v : out) {
            if (v.sweep == "default" || v.sweep == "step") {
                Variant g = v;
                g.gl = true;
                g.isDefault = false;
                glRows.push_back(g);
            }
        }
        if (backend == "gl") {
            out.clear();
        }
        out.insert(out.end(), glRows.begin(), glRows.end());
    }
    return out;
}

struct PresetReport {
    std::string preset;
    std::string mode;
    double floatVsDoubleMax = 0.0;
    double floatVsDoubleRmse = 0.0;  // pooled over the views
    std::string defaultsLine;
};

std::string machineLine() {
    std::string model;
    std::ifstream f("/proc/cpuinfo");
    std::string line;
    while (std::getline(f, line)) {
        if (line.rfind("model name", 0) == 0) {
            model = line.substr(line.find(':') + 2);
            break;
        }
    }
#ifdef NDEBUG
    const char* build = "optimised build (NDEBUG)";
#else
    const char* build = "debug build (assertions on)";
#endif
    return model + ", " + std::to_string(std::thread::hardware_concurrency()) +
           " hardware threads, " + build;
}

std::string volumeTag(const std::string& path) {
    std::string t = fs::path(path).filename().string();
    if (t.empty()) {
        t = fs::path(path).parent_path().filename().string();
    }
    std::replace(t.begin(), t.end(), ':', '_');
    return t.empty() ? "volume" : t;
}

}  // namespace

int runBench(const BenchOptions& o) {
    const auto tStart = std::chrono::steady_clock::now();
    fs::create_directories(o.out);
    std::vector<std::string> presets = o.presets;
    if (presets.empty()) {
        for (const char* n : {"liver-boundary", "liver-dmip", "liver-iso", "liver-dvr"}) {
            presets.emplace_back(n);
        }
    }
    for (std::string& p : presets) {
        p = app::resolvePreset(p).string();
    }
    int width = o.quick ? 256 : 512;
    int height = width;
    if (!o.size.empty() && (std::sscanf(o.size.c_str(), "%dx%d", &width, &height) != 2 ||
                            width < 1 || height < 1 || width > 8192 || height > 8192)) {
        throw std::invalid_argument("--size: expected WxH, got '" + o.size + "'");
    }
    const int views = o.quick ? std::min(o.views, 2) : o.views;
    const int repeat = o.quick ? 1 : o.repeat;
    if (o.backend != "cpu" && o.backend != "gl" && o.backend != "both") {
        throw std::invalid_argument("--backend: expected cpu, gl or both, got '" + o.backend + "'");
    }
    ChosenRenderer gl;
    if (o.backend != "cpu") {
        gl = chooseRenderer("gl");
        if (!gl.gl) {
            throw std::runtime_error("--backend " + o.backend + ": " + gl.note);
        }
        std::fprintf(stderr, "focal bench: GL rows on %s\n", gl.glDescription.c_str());
    }

    std::ostringstream doc;
    doc << "# Benchmarks: run time against error\n\n";
    doc << "Generated by `" << o.commandLine << "` (run from the repository root); do not edit by "
        << "hand, rerun it.\n\n";
    doc << "- Machine: " << machineLine() << ". Timings are wall-clock `render()` times and depend "
        << "on the load of the machine at the time.\n";
    {
        const std::time_t now = std::time(nullptr);
        char buf[64];
        std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
        doc << "- Date: " << buf << "\n";
    }
    doc << "- Image " << width << "x" << height << ", " << views << " views (the preset camera "
        << "orbited in 40 deg steps), median of " << repeat
        << " timed frames per view after one warm-up "
        << "frame. Error: METHOD §4 against the reference mode (double, h = s_min/16, exact TF, no "
        << "jitter / termination / skipping) of the same view, over covered pixels; RMSE pooled "
        << "over views, max over views, SSIM mean.\n";
    doc << "- Sweeps are one factor at a time around the preset's settings (`default` row).\n";
    if (gl.gl) {
        doc << "- Rows with backend `gl` are drawn by the OpenGL backend on " << gl.glDescription
            << " (docs/GL.md), errors against the same CPU reference.\n";
    }
    doc << "\n";

    for (const std::string& volPath : o.volumes) {
        io::LoadOptions lo;
        lo.progress = terminalProgress();
        const VolumePtr volume = io::loadVolume(volPath, lo);
        printReaderWarnings(stderr, *volume, o.verbose, "focal: warning: ");
        const std::string tag = volumeTag(volPath);
        std::vector<BenchPoint> points;
        std::vector<PresetReport> reports;
        const double smin = volume->minSpacingMm();
        for (const std::string& presetPath : presets) {
            io::PresetLoad loaded = io::loadPreset(presetPath);
            io::Preset& p = loaded.preset;
            p.settings.validate();
            Scene sc(volume, p, width, height, views);
            const std::string pname = fs::path(presetPath).stem().string();
            std::fprintf(stderr, "focal bench: %s / %s: reference...\n", tag.c_str(),
                         pname.c_str());
            std::map<std::pair<int, int>, Measured> refs;
            auto reference = [&](int w, int h) -> const Measured& {
                auto it = refs.find({w, h});
                if (it == refs.end()) {
                    Variant rv;
                    rv.settings = p.settings;
                    rv.settings.sampling.reference = true;
                    rv.width = w;
                    rv.height = h;
                    it = refs.emplace(std::make_pair(w, h), measure(sc, rv, 1)).first;
                }
                return it->second;
            };
            PresetReport rep;
            rep.preset = pname;
            rep.mode = modeName(p);
            const Image* floatNoJitter = nullptr;
            Measured floatNoJitterM;
            for (const Variant& v : variants(sc, width, height, o.quick, o.backend)) {
                const Measured& ref = reference(v.width, v.height);
                std::fprintf(stderr, "focal bench: %s / %s: %s = %s\n", tag.c_str(), pname.c_str(),
                             v.sweep.c_str(), v.value.c_str());
                Measured m = measure(sc, v, repeat, gl.renderer.get());
                BenchPoint bp;
                bp.volume = tag;
                bp.preset = pname;
                bp.mode = rep.mode;
                bp.sweep = v.sweep;
                bp.value = v.value;
                bp.stepMm = resolvedStepMm(v.settings, smin);
                bp.stepVoxels = bp.stepMm / smin;
                bp.terminationEps = v.settings.sampling.earlyTerminationEps;
                bp.skipping = v.settings.skip.bricks;
                bp.jitter = v.settings.sampling.jitter;
                bp.threads = v.threads > 0 ? v.threads
                                           : static_cast<int>(std::thread::hardware_concurrency());
                bp.width = v.width;
                bp.height = v.height;
                bp.gradientOperator = toString(v.op);
                bp.precision = v.doublePath ? "double" : "float";
                bp.backend = v.gl ? "gl" : "cpu";
                bp.frameMs = m.medianMs;
                bp.cellsSampled = m.cells;
                bp.isDefault = v.isDefault;
                double mse = 0.0, ssim = 0.0, amse = 0.0;
                int ssimN = 0;
                for (std::size_t i = 0; i < m.images.size(); ++i) {
                    const ImageMetrics im = compareImages(m.images[i], ref.images[i]);
                    mse += im.rmse * im.rmse;
                    amse += im.alphaRmse * im.alphaRmse;
                    bp.maxAbs = std::max(bp.maxAbs, im.maxAbs);
                    bp.alphaMaxAbs = std::max(bp.alphaMaxAbs, im.alphaMaxAbs);
                    if (im.ssim) {
                        ssim += *im.ssim;
                        ++ssimN;
                    }
                }
                const double n = static_cast<double>(std::max<std::size_t>(1, m.images.size()));
                bp.rmse = std::sqrt(mse / n);
                bp.alphaRmse = std::sqrt(amse / n);
                bp.psnrDb = bp.rmse > 0.0 ? -20.0 * std::log10(bp.rmse)
                                          : std::numeric_limits<double>::infinity();
                bp.ssim = ssimN > 0 ? ssim / ssimN : std::numeric_limits<double>::quiet_NaN();
                points.push_back(bp);
                if (v.sweep == "precision" && !v.doublePath) {
                    floatNoJitterM = std::move(m);
                    floatNoJitter =
                        floatNoJitterM.images.empty() ? nullptr : &floatNoJitterM.images[0];
                } else if (v.sweep == "precision" && v.doublePath && floatNoJitter != nullptr) {
                    for (std::size_t i = 0; i < m.images.size(); ++i) {
                        const ImageMetrics im =
                            compareImages(floatNoJitterM.images[i], m.images[i]);
                        rep.floatVsDoubleMax = std::max(rep.floatVsDoubleMax, im.maxAbs);
                        rep.floatVsDoubleRmse +=
                            im.rmse * im.rmse / static_cast<double>(m.images.size());
                    }
                    rep.floatVsDoubleRmse = std::sqrt(rep.floatVsDoubleRmse);
                }
            }
            reports.push_back(rep);
        }
        markPareto(points);
        // Defaults against the data: the fastest point with RMSE <= 1/255 per preset.
        for (PresetReport& rep : reports) {
            const BenchPoint* best = nullptr;
            const BenchPoint* def = nullptr;
            for (const BenchPoint& bp : points) {
                if (bp.preset != rep.preset) {
                    continue;
                }
                if (bp.isDefault) {
                    def = &bp;
                }
                if (bp.rmse <= kRmseTarget && bp.precision == "float" && bp.sweep != "threads" &&
                    bp.sweep != "size" && (best == nullptr || bp.frameMs < best->frameMs)) {
                    best = &bp;
                }
            }
            std::ostringstream l;
            l << "`" << rep.preset << "` (" << rep.mode << "): default ";
            if (def != nullptr) {
                l << "h = " << fmt("%.3g", def->stepMm) << " mm (" << fmt("%.3g", def->stepVoxels)
                  << " vox), e = " << fmt("%.3g", def->terminationEps * 255.0) << "/255, skipping "
                  << (def->skipping ? "on" : "off") << ", jitter " << (def->jitter ? "on" : "off")
                  << ": " << fmt("%.1f", def->frameMs) << " ms, RMSE " << fmt("%.2e", def->rmse)
                  << (def->rmse <= kRmseTarget ? " (<= 1/255)" : " (ABOVE 1/255)")
                  << (def->pareto ? ", on the Pareto front" : ", not on the Pareto front");
            }
            if (best != nullptr) {
                l << "; fastest point at RMSE <= 1/255: " << best->sweep << " = " << best->value
                  << " (" << fmt("%.1f", best->frameMs) << " ms, RMSE " << fmt("%.2e", best->rmse)
                  << ")";
                if (best == def) {
                    l << " = the default";
                }
            } else {
                l << "; no swept point reaches RMSE <= 1/255";
            }
            l << ". Float vs double (jitter off, same h), max |error|: "
              << fmt("%.2e", rep.floatVsDoubleMax) << " = "
              << fmt("%.3f", rep.floatVsDoubleMax * 255.0) << "/255"
              << (rep.floatVsDoubleMax > 0.5 / 255.0 ? " (ABOVE 0.5/255)" : "") << ", RMSE "
              << fmt("%.2e", rep.floatVsDoubleRmse);
            rep.defaultsLine = l.str();
        }
        const fs::path dir(o.out);
        const std::string csvName = "bench_" + tag + ".csv";
        const std::string mdName = "bench_" + tag + ".md";
        const std::string svgName = "bench_" + tag + ".svg";
        std::ofstream(dir / csvName) << benchCsv(points);
        const std::string table = benchMarkdown(points);
        std::ofstream(dir / mdName) << table;
        std::ofstream(dir / svgName)
            << benchSvg(points, "focal bench: " + tag + " " + std::to_string(width) + "x" +
                                    std::to_string(height));
        doc << "## " << tag << " (" << volume->dims().x << "x" << volume->dims().y << "x"
            << volume->dims().z << ", s_min " << fmt("%.3g", smin) << " mm)\n\n";
        doc << "![time vs error](bench/" << svgName << ")\n\n";
        doc << "Raw: [CSV](bench/" << csvName << "), [table](bench/" << mdName << ").\n\n";
        doc << "### Defaults against the Pareto front (RMSE <= 1/255)\n\n";
        for (const PresetReport& rep : reports) {
            doc << "- " << rep.defaultsLine << "\n";
        }
        doc << "\n### All points\n\n" << table << "\n";
        std::printf("%s: wrote %s, %s, %s\n", tag.c_str(), (dir / csvName).c_str(),
                    (dir / mdName).c_str(), (dir / svgName).c_str());
    }
    if (!o.noConvergence) {
        const std::vector<double> steps = {2.0, 1.0, 0.5, 0.25, 0.125};
        std::vector<ConvergenceResult> conv;
        for (ConvergenceScene s :
             {ConvergenceScene::ConstantMedium, ConvergenceScene::LinearRampExtinction}) {
            for (bool dbl : {true, false}) {
                conv.push_back(runConvergence(s, dbl, steps));
            }
        }
        const std::string table = convergenceMarkdown(conv);
        std::ofstream(fs::path(o.out) / "bench_convergence.md") << table;
        doc << "## Convergence (METHOD §8)\n\n"
            << "Midpoint rule (one sample per lattice cell, at its midpoint) on a 16x4x4 volume "
               "at 1 mm, rays along +x through the 16 mm box, error = mean over 16 stratified "
               "jitters of |alpha - exact| (colour white, so also |r - exact|). "
               "constant-medium: alpha 0.3/mm, closed form 1 - 0.7^16 (exact for every h, so no "
               "order). linear-ramp-extinction: f = x, alpha_tf from 0 to 0.6 over the data, "
               "h_ref 5 mm, sigma = -ln(1 - alpha_tf)/h_ref integrated in closed form. Documented "
               "order of the rule: 2.\n\n"
            << table << "\n";
    }
    if (!o.stressLog.empty()) {
        std::ifstream f(o.stressLog);
        std::string line, last;
        std::vector<std::string> failed;
        while (std::getline(f, line)) {
            if (line.rfind("focal stress:", 0) == 0) {
                last = line;
            } else if (line.rfind("FAIL ", 0) == 0) {
                failed.push_back(line.substr(5));
            }
        }
        doc << "## Numerical stress search\n\n";
        if (!last.empty()) {
            doc << "From `" << o.stressLog << "` (raw output of `focal stress --count 10000`):\n\n"
                << "    " << last << "\n\n";
            for (const std::string& name : failed) {
                doc << "- failing scene `" << name << "`: rerun with `focal stress --case " << name
                    << "`\n";
            }
            doc << (failed.empty() ? "" : "\n");
        } else {
            doc << "(no summary line found in `" << o.stressLog << "`)\n\n";
        }
    }
    const double totalS =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - tStart).count();
    doc << "Total time of this `focal bench` run: " << fmt("%.0f", totalS) << " s.\n";
    if (!o.doc.empty()) {
        std::ofstream f(o.doc);
        f << doc.str();
        if (!f) {
            throw io::IoError(o.doc, "could not write the report");
        }
    }
    std::ofstream(fs::path(o.out) / "bench_report.md") << doc.str();
    std::printf("focal bench: done in %.0f s\n", totalS);
    return 0;
}

}  // namespace focal::cli
