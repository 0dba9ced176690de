// GlRenderer: textures of the volume and its features, the transfer functions as storage buffers,
// the per-frame uniforms and one compute dispatch over the requested region (docs/GL.md).
// Choices: int16 voxels, the int16 gradient and the mask as integer textures read by texelFetch
// (the CPU's own copies, bit for bit: no filtering or format error), trilinear in the shader.
#include "renderer/gl/gl_renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "renderer/core/camera.h"
#include "renderer/features/brick_grid.h"
#include "renderer/focal/focal_footprint.h"
#include "renderer/focal/focal_shape.h"
#include "renderer/gl/gl_util.h"

namespace focal::gl {

extern const char* const kRaycastShaderSource;  // shaders/raycast.comp.glsl, embedded by CMake

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The SSBO layouts of raycast.comp.glsl (std430: vec4-aligned structs).
struct TfHeaderG {
    std::int32_t pointFirst = 0, pointCount = 0, objectFirst = 0, objectCount = 0;
    std::int32_t outsideTransparent = 0, labelFirst = 0, hasLabels = 0, pad = 0;
};
struct Vec4Pair {
    std::array<float, 4> a{};
    std::array<float, 4> b{};
};

struct TfBuffers {
    std::array<TfHeaderG, 2> headers{};
    std::vector<Vec4Pair> points;
    std::vector<Vec4Pair> objects;
    std::vector<std::array<float, 4>> labels;
};

void appendTf(TfBuffers& buf, int region, const TransferFunction& tf, bool labels) {
    TfHeaderG& h = buf.headers[static_cast<std::size_t>(region)];
    h.pointFirst = static_cast<std::int32_t>(buf.points.size());
    h.pointCount = static_cast<std::int32_t>(tf.points.size());
    for (const TfPoint& p : tf.points) {
        buf.points.push_back({{p.colour.x, p.colour.y, p.colour.z, p.alpha}, {p.valueHu, 0, 0, 0}});
    }
    h.objectFirst = static_cast<std::int32_t>(buf.objects.size());
    for (const TfObject& o : tf.objects) {
        if (o.kind != TfObjectKind::HuInterval) {
            continue;
        }
        buf.objects.push_back({{o.colour.x, o.colour.y, o.colour.z, o.opacity},
                               {o.loHu, o.hiHu, o.softEdgeHu, o.enabled ? 1.0f : 0.0f}});
        ++h.objectCount;
    }
    // TransferFunction::evaluate counts every object (labels too) in "has objects".
    if (h.objectCount == 0 && !tf.objects.empty()) {
        buf.objects.push_back({{0, 0, 0, 0}, {1.0f, 0.0f, 0.0f, 0.0f}});  // never contains v
        h.objectCount = 1;
    }
    h.outsideTransparent = tf.outside == OutsideObjects::Transparent ? 1 : 0;
    h.labelFirst = static_cast<std::int32_t>(buf.labels.size());
    h.hasLabels = labels && tf.hasLabelObjects() ? 1 : 0;
    if (h.hasLabels != 0) {
        std::vector<std::array<float, 4>> table(TransferFunction::kMaxLabel + 1,
                                                {0.0f, 0.0f, 0.0f, -1.0f});
        for (const TfObject& o : tf.objects) {
            if (o.kind != TfObjectKind::Label || o.label < 0 ||
                o.label > TransferFunction::kMaxLabel) {
                continue;
            }
            auto& e = table[static_cast<std::size_t>(o.label)];
            if (e[3] >= 0.0f && e[3] < 2.0f) {
                continue;  // an enabled object with this label came first
            }
            if (o.enabled) {
                const dvec4 c = tf.evaluate(0.0, o.label);
                e = {static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(c.z),
                     static_cast<float>(c.w)};
            } else {
                e = {0.0f, 0.0f, 0.0f, 2.0f};
            }
        }
        buf.labels.insert(buf.labels.end(), table.begin(), table.end());
    }
}

// The volume texture's format for these options and voxels (hardware filtering needs a
// filterable one).
GlVolumeFormat effectiveVolumeFormat(const GlRendererOptions& o, const Volume& v) {
    if (v.voxelType() != VoxelType::Int16) {
        return GlVolumeFormat::Float32;
    }
    return o.hardwareFilter && o.volume == GlVolumeFormat::Int16 ? GlVolumeFormat::Snorm16
                                                                 : o.volume;
}

}  // namespace

GlVolumeFormat parseGlVolumeFormat(const std::string& word) {
    if (word == "int16") {
        return GlVolumeFormat::Int16;
    }
    if (word == "snorm16") {
        return GlVolumeFormat::Snorm16;
    }
    if (word == "float32") {
        return GlVolumeFormat::Float32;
    }
    throw std::invalid_argument("GL volume format: expected int16, snorm16 or float32, got '" +
                                word + "'");
}

GlGradientFormat parseGlGradientFormat(const std::string& word) {
    if (word == "int16") {
        return GlGradientFormat::Int16;
    }
    if (word == "snorm16") {
        return GlGradientFormat::Snorm16;
    }
    throw std::invalid_argument("GL gradient format: expected int16 or snorm16, got '" + word +
                                "'");
}

const char* toString(GlVolumeFormat f) {
    switch (f) {
        case GlVolumeFormat::Snorm16:
            return "snorm16";
        case GlVolumeFormat::Float32:
            return "float32";
        case GlVolumeFormat::Int16:
            break;
    }
    return "int16";
}

const char* toString(GlGradientFormat f) {
    return f == GlGradientFormat::Snorm16 ? "snorm16" : "int16";
}

struct GlRenderer::Textures {
    GLuint volumeI = 0, volumeF = 0, mask = 0, gradient = 0, labels = 0, out = 0, depth = 0;
    GLuint dummyI = 0, dummyF = 0, dummyU = 0;
    GLuint magnitude = 0, gradientSnorm = 0;
    GlVolumeFormat volumeFormat = GlVolumeFormat::Int16;
    std::shared_ptr<const FeatureVolumes::Magnitude> magnitudePart;
    std::array<GLuint, 4> ssbo{};
    const Volume* volume = nullptr;
    std::uint64_t volumeHash = 0;
    // The parts the textures were made from, held so that their memory cannot be reused by a
    // newer build at the same address while a texture is keyed by it.
    std::shared_ptr<const FeatureVolumes::Mask> maskPart;
    std::shared_ptr<const FeatureVolumes::Gradient> gradientPart;
    const Volume* labelVolume = nullptr;
    std::uint64_t labelHash = 0;
    int outW = 0, outH = 0;

    ~Textures() {
        for (GLuint* t : {&volumeI, &volumeF, &mask, &gradient, &labels, &out, &depth, &dummyI,
                          &dummyF, &dummyU, &magnitude, &gradientSnorm}) {
            deleteTexture(*t);
        }
        glDeleteBuffers(4, ssbo.data());
    }
};

GlRenderer::GlRenderer(GlContext& context) : m_context(context) {
    m_context.makeCurrent();
    m_program = compileProgram(kRaycastShaderSource, "the GL ray caster (raycast.comp.glsl)");
    m_tex = std::make_unique<Textures>();
    const std::int16_t zeroI = 0;
    const float zeroF = 0.0f;
    const std::uint8_t zeroU = 0;
    m_tex->dummyI = texture3d(GL_R16I, 1, 1, 1, GL_RED_INTEGER, GL_SHORT, &zeroI, 1, "dummy");
    m_tex->dummyF = texture3d(GL_R32F, 1, 1, 1, GL_RED, GL_FLOAT, &zeroF, 1, "dummy");
    m_tex->dummyU =
        texture3d(GL_R8UI, 1, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_BYTE, &zeroU, 1, "dummy");
    glGenBuffers(4, m_tex->ssbo.data());
    checkGl("GL renderer set-up");
    m_skip = std::make_unique<GlSkipTables>(m_context);
}

GlRenderer::~GlRenderer() {
    m_context.makeCurrent();
    m_skip.reset();
    m_tex.reset();
    if (m_program != 0) {
        glDeleteProgram(m_program);
    }
}

std::uint64_t GlRenderer::textureBytes(const RenderInputs& in) {
    if (in.volume == nullptr) {
        return 0;
    }
    const ivec3 n = in.volume->dims();
    const std::uint64_t voxels = static_cast<std::uint64_t>(n.x) * static_cast<std::uint64_t>(n.y) *
                                 static_cast<std::uint64_t>(n.z);
    std::uint64_t perVoxel = in.volume->voxelType() == VoxelType::Int16 ? 2u : 4u;
    const FeatureVolumes* f = in.features;
    perVoxel += f != nullptr && f->hasMask() ? 1u : 0u;
    perVoxel += f != nullptr && f->hasGradient() ? 8u : 0u;
    perVoxel += in.labels != nullptr && in.labels->dims() == n ? 2u : 0u;
    return voxels * perVoxel;
}

std::optional<std::string> GlRenderer::unsupported(const RenderInputs& in,
                                                   const RenderSettings& settings) const {
    if (m_lost) {
        return *m_lost;
    }
    RenderSettings s = settings;
    s.validate();
    if (s.sampling.reference) {
        return "the reference mode (double precision) runs on the CPU only";
    }
    if (s.debug == DebugView::BrickOccupancy || s.debug == DebugView::SamplesPerPixel) {
        return "debug view " + std::string(toString(s.debug)) +
               " (it counts the CPU walk's bricks and cells)";
    }
    const FeatureVolumes* f = in.features;
    if ((s.debug == DebugView::GradientMagnitude && (f == nullptr || !f->hasMagnitude())) ||
        (s.debug == DebugView::Mask && (f == nullptr || !f->hasMask()))) {
        return "debug view " + std::string(toString(s.debug)) + " without its feature";
    }
    if (in.volume != nullptr) {
        const ivec3 n = in.volume->dims();
        const int limit = m_context.info().max3dTextureSize;
        if (n.x > limit || n.y > limit || n.z > limit) {
            return "volume " + std::to_string(n.x) + "x" + std::to_string(n.y) + "x" +
                   std::to_string(n.z) + " exceeds GL_MAX_3D_TEXTURE_SIZE " + std::to_string(limit);
        }
        // Memory: checked when a volume's textures are about to be made (the driver's free
        // memory then still counts the ones they replace, which we add back).
        if (m_tex->volume != in.volume || m_tex->volumeHash != in.volume->contentHash() ||
            m_memoryBudget) {
            const std::optional<std::uint64_t> free =
                m_memoryBudget ? m_memoryBudget : m_context.freeMemoryBytes();
            const std::uint64_t need = textureBytes(in);
            const std::uint64_t have =
                free ? *free + (m_memoryBudget ? 0 : m_residentBytes) : ~std::uint64_t{0};
            if (need > have) {
                auto mib = [](std::uint64_t b) {
                    return std::to_string((b + (1u << 20) - 1) >> 20) + " MiB";
                };
                return "volume " + std::to_string(n.x) + "x" + std::to_string(n.y) + "x" +
                       std::to_string(n.z) + " needs " + mib(need) + " of GPU textures, " +
                       (m_memoryBudget ? "over the budget of " + mib(have)
                                       : "the GPU has " + mib(have) + " free");
            }
        }
    }
    return std::nullopt;
}

void GlRenderer::render(const RenderInputs& inputs, const RenderSettings& settings,
                        const PixelRegion& region, Image& image, FrameStats& stats) {
    std::optional<std::string> why = unsupported(inputs, settings);
    if (!why) {
        try {
            drawOnGpu(inputs, settings, region, image, stats);
            m_lost = m_context.lost();
            if (!m_lost) {
                m_lastBackend = "gl";
                return;
            }
            why = *m_lost;  // what the GPU wrote after a reset is undefined
        } catch (const GlError& e) {
            m_lost = m_context.lost();
            why = m_lost ? *m_lost : std::string(e.what());
        }
    }
    m_fallback.render(inputs, settings, region, image, stats);
    m_lastBackend = "cpu (fall-back: " + *why + ")";
}

void GlRenderer::upload(const RenderInputs& in) {
    Textures& t = *m_tex;
    const Volume& vol = *in.volume;
    const ivec3 n = vol.dims();
    const GlVolumeFormat format = effectiveVolumeFormat(m_options, vol);
    if (t.volume != &vol || t.volumeHash != vol.contentHash() || t.volumeFormat != format) {
        deleteTexture(t.volumeI);
        deleteTexture(t.volumeF);
        t.volume = nullptr;
        if (vol.voxelType() != VoxelType::Int16) {
            t.volumeF = texture3d(GL_R32F, n.x, n.y, n.z, GL_RED, GL_FLOAT,
                                  vol.floatVoxels().data(), 4, "uploading the float volume");
        } else if (format == GlVolumeFormat::Int16) {
            t.volumeI = texture3d(GL_R16I, n.x, n.y, n.z, GL_RED_INTEGER, GL_SHORT,
                                  vol.int16Voxels().data(), 2, "uploading the int16 volume");
        } else if (format == GlVolumeFormat::Snorm16) {
            t.volumeF = texture3d(GL_R16_SNORM, n.x, n.y, n.z, GL_RED, GL_SHORT,
                                  vol.int16Voxels().data(), 2, "uploading the volume (R16_SNORM)");
        } else {
            const auto src = vol.int16Voxels();
            const std::vector<float> converted(src.begin(), src.end());
            t.volumeF = texture3d(GL_R32F, n.x, n.y, n.z, GL_RED, GL_FLOAT, converted.data(), 4,
                                  "uploading the volume (R32F)");
        }
        t.volumeFormat = format;
        t.volume = &vol;
        t.volumeHash = vol.contentHash();
        m_residentBytes = textureBytes(in);
    }
    const FeatureVolumes* f = in.features;
    const auto maskPart = f != nullptr && f->hasMask() ? f->maskPart() : nullptr;
    if (maskPart != t.maskPart) {
        deleteTexture(t.mask);
        t.maskPart = nullptr;
        if (maskPart != nullptr) {
            t.mask = texture3d(GL_R8UI, n.x, n.y, n.z, GL_RED_INTEGER, GL_UNSIGNED_BYTE,
                               f->maskData(), 1, "uploading the boundary mask");
        }
        t.maskPart = maskPart;
    }
    const auto gradPart = f != nullptr && f->hasGradient() ? f->gradientPart() : nullptr;
    const bool gradSnorm = m_options.gradient == GlGradientFormat::Snorm16;
    if (gradPart != t.gradientPart || (gradSnorm != (t.gradientSnorm != 0))) {
        deleteTexture(t.gradient);
        deleteTexture(t.gradientSnorm);
        t.gradientPart = nullptr;
        if (gradPart != nullptr && !gradSnorm) {
            t.gradient = texture3d(GL_RGB16I, n.x, n.y, n.z, GL_RGB_INTEGER, GL_SHORT,
                                   gradPart->quantised.data(), 2, "uploading the gradient");
        } else if (gradPart != nullptr) {
            // Four components: RGBA16_SNORM is the 16-bit normalised format every GPU renders.
            const std::size_t voxels = gradPart->quantised.size();
            std::vector<std::int16_t> rgba(voxels * 4, 0);
            for (std::size_t i = 0; i < voxels; ++i) {
                for (std::size_t c = 0; c < 3; ++c) {
                    rgba[4 * i + c] = gradPart->quantised[i][c];
                }
            }
            t.gradientSnorm = texture3d(GL_RGBA16_SNORM, n.x, n.y, n.z, GL_RGBA, GL_SHORT,
                                        rgba.data(), 2, "uploading the gradient (RGBA16_SNORM)");
        }
        t.gradientPart = gradPart;
    }
    const Volume* labels =
        in.labels != nullptr && in.labels->dims() == n && in.labels->voxelType() == VoxelType::Int16
            ? in.labels
            : nullptr;
    if (labels != t.labelVolume || (labels != nullptr && labels->contentHash() != t.labelHash)) {
        deleteTexture(t.labels);
        t.labelVolume = nullptr;
        if (labels != nullptr) {
            t.labels = texture3d(GL_R16I, n.x, n.y, n.z, GL_RED_INTEGER, GL_SHORT,
                                 labels->int16Voxels().data(), 2, "uploading the label volume");
            t.labelHash = labels->contentHash();
        }
        t.labelVolume = labels;
    }
}

void GlRenderer::drawOnGpu(const RenderInputs& in, const RenderSettings& settings,
                           const PixelRegion& requested, Image& image, FrameStats& stats) {
    const auto t0 = std::chrono::steady_clock::now();
    stats = FrameStats{};
    const PixelRegion region = requested.clipped(image.width(), image.height());
    const int rw = region.x1 - region.x0;
    const int rh = region.y1 - region.y0;
    if (rw <= 0 || rh <= 0) {
        return;
    }
    stats.pixels = static_cast<std::uint64_t>(rw) * static_cast<std::uint64_t>(rh);
    RenderSettings s = settings;
    s.validate();
    auto clearRegion = [&] {
        for (int y = region.y0; y < region.y1; ++y) {
            for (int x = region.x0; x < region.x1; ++x) {
                image.at(x, y) = vec4(0.0f);
            }
        }
    };
    if (in.volume == nullptr || in.camera == nullptr || in.camera->validate().has_value()) {
        clearRegion();
        stats.frameMs = msSince(t0);
        return;
    }
    m_context.makeCurrent();
    upload(in);
    Textures& t = *m_tex;
    if (t.outW != rw || t.outH != rh) {
        deleteTexture(t.out);
        deleteTexture(t.depth);
        glGenTextures(1, &t.out);
        glBindTexture(GL_TEXTURE_2D, t.out);
        glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, rw, rh);
        glGenTextures(1, &t.depth);
        glBindTexture(GL_TEXTURE_2D, t.depth);
        glTexStorage2D(GL_TEXTURE_2D, 1, GL_R32F, rw, rh);
        checkGl("allocating the output image");
        t.outW = rw;
        t.outH = rh;
    }

    const Volume& vol = *in.volume;
    const ivec3 n = vol.dims();
    const double sMin = vol.minSpacingMm();
    const FocalShape* shape = CpuRenderer::activeShape(in, s);
    TransferFunction emptyTf;
    const TransferFunction& ctxTf = in.contextTf != nullptr ? *in.contextTf : emptyTf;
    const TransferFunction& focTf = in.focalTf != nullptr ? *in.focalTf : ctxTf;
    const bool labelsUsable = t.labelVolume != nullptr;
    TfBuffers buf;
    appendTf(buf, 0, ctxTf, labelsUsable);
    appendTf(buf, 1, focTf, labelsUsable);
    auto ssbo = [&](int binding, const void* data, std::size_t bytes) {
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, t.ssbo[static_cast<std::size_t>(binding - 1)]);
        const std::array<float, 4> one{};
        glBufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(bytes > 0 ? bytes : 16),
                     bytes > 0 ? data : one.data(), GL_STREAM_DRAW);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, static_cast<GLuint>(binding),
                         t.ssbo[static_cast<std::size_t>(binding - 1)]);
    };
    ssbo(1, buf.headers.data(), sizeof(buf.headers));
    ssbo(2, buf.points.data(), buf.points.size() * sizeof(Vec4Pair));
    ssbo(3, buf.objects.data(), buf.objects.size() * sizeof(Vec4Pair));
    ssbo(4, buf.labels.data(), buf.labels.size() * sizeof(std::array<float, 4>));
    checkGl("uploading the transfer functions");

    const bool skipUsable = s.skip.bricks && in.bricks != nullptr && !in.bricks->empty() &&
                            in.bricks->volumeDims() == n;
    const bool dmipMagnitude =
        s.context.mode == ContextMode::Dmip && in.features != nullptr &&
        in.features->settings().contourSource == ContourSource::GradientMagnitude &&
        in.features->hasMagnitude();
    // The tables are made on the GPU, again only when the grid, the mode's rule or a TF's
    // visible ranges changed (not for a camera or focal move).
    SkipTablesKey skipKey;
    if (skipUsable) {
        skipKey = skipTablesKey(*in.bricks, s, ctxTf, focTf, shape != nullptr, dmipMagnitude);
    }
    m_skip->update(skipKey);
    const GLuint skipTex = m_skip->texture();
    const ivec3 bc = skipUsable ? in.bricks->brickCounts() : ivec3(1);
    if ((s.debug == DebugView::GradientMagnitude || dmipMagnitude) && in.features != nullptr &&
        in.features->magnitudePart() != t.magnitudePart) {
        deleteTexture(t.magnitude);
        t.magnitudePart = nullptr;
        t.magnitude = texture3d(GL_R32F, n.x, n.y, n.z, GL_RED, GL_FLOAT,
                                in.features->magnitudeData(), 4, "uploading |g|");
        t.magnitudePart = in.features->magnitudePart();
    }

    glUseProgram(m_program);
    auto loc = [&](const char* name) { return glGetUniformLocation(m_program, name); };
    auto set1i = [&](const char* name, int v) { glUniform1i(loc(name), v); };
    auto set1f = [&](const char* name, float v) { glUniform1f(loc(name), v); };
    auto set1d = [&](const char* name, double v) { glUniform1d(loc(name), v); };
    auto set3d = [&](const char* name, const dvec3& v) { glUniform3d(loc(name), v.x, v.y, v.z); };
    auto set3f = [&](const char* name, const vec3& v) { glUniform3f(loc(name), v.x, v.y, v.z); };
    auto setM3d = [&](const char* name, const dmat3& m) {
        glUniformMatrix3dv(loc(name), 1, GL_FALSE, &m[0][0]);
    };

    const CameraFrame cam = cameraFrame(*in.camera, image.width(), image.height());
    glUniform2i(loc("uImageSize"), image.width(), image.height());
    glUniform2i(loc("uRegionOrigin"), region.x0, region.y0);
    glUniform2i(loc("uRegionSize"), rw, rh);
    set1i("uOrthographic", cam.projection == Projection::Orthographic ? 1 : 0);
    set3d("uEye", cam.eyeMm);
    set3d("uForward", cam.forward);
    set3d("uRight", cam.right);
    set3d("uUp", cam.upOrtho);
    set1d("uHalfWidth", cam.halfWidth);
    set1d("uHalfHeight", cam.halfHeight);
    set1d("uNearMm", cam.nearMm);

    glUniform3i(loc("uDims"), n.x, n.y, n.z);
    set1i("uFloatVoxels", t.volumeF != 0 ? 1 : 0);
    set1f("uVolumeScale", t.volumeFormat == GlVolumeFormat::Snorm16 ? 32767.0f : 1.0f);
    const bool hardwareFilter = m_options.hardwareFilter && t.volumeF != 0;
    set1i("uHardwareFilter", hardwareFilter ? 1 : 0);
    if (t.volumeF != 0) {
        glBindTexture(GL_TEXTURE_3D, t.volumeF);
        const GLint filter = hardwareFilter ? GL_LINEAR : GL_NEAREST;
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, filter);
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, filter);
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    }
    set3d("uOriginMm", vol.geometry().originMm);
    setM3d("uIndexFromWorld", vol.indexFromWorldLinear());
    setM3d("uGradWorldFromIndex", glm::transpose(vol.indexFromWorldLinear()));
    // METHOD §5 dmip depth: the volume box corners along the view axis (CpuRenderer's setupDepth).
    double zLo = kInfinity, zHi = -kInfinity;
    for (int c = 0; c < 8; ++c) {
        const dvec3 idx((c & 1) ? n.x - 0.5 : -0.5, (c & 2) ? n.y - 0.5 : -0.5,
                        (c & 4) ? n.z - 0.5 : -0.5);
        const double z = glm::dot(vol.worldFromIndex(idx) - cam.eyeMm, cam.forward);
        zLo = std::fmin(zLo, z);
        zHi = std::fmax(zHi, z);
    }
    set1d("uZNear", zLo);
    set1d("uZFar", zHi > zLo ? zHi : zLo + 1.0);
    set3d("uViewAxis", cam.forward);

    set1d("uStepMm", resolvedStepMm(s, sMin));
    set1i("uJitter", s.sampling.jitter ? 1 : 0);
    glUniform1ui(loc("uSeed"), s.sampling.seed);
    set1f("uTerminationEps", s.sampling.earlyTerminationEps);
    const FeatureVolumes* f = in.features;
    const bool gpuFeatures = m_gpuFeatures != nullptr &&
                             m_gpuFeatures->volumeHash() == vol.contentHash() &&
                             m_gpuFeatures->maskTexture() != 0;
    const GLuint maskTex = gpuFeatures ? m_gpuFeatures->maskTexture() : t.mask;
    const GLuint gradTex = gpuFeatures ? m_gpuFeatures->gradientTexture() : t.gradient;
    // The GPU-built gradient is integer; the snorm option applies to the uploaded one.
    const GLuint gradSnormTex = gpuFeatures ? 0 : t.gradientSnorm;
    set1i("uGradientSnorm", gradSnormTex != 0 ? 1 : 0);
    double gradEps = 1e-6 * static_cast<double>(vol.maxValue() - vol.minValue()) / sMin;
    if (gpuFeatures) {
        gradEps = static_cast<double>(m_gpuFeatures->epsilon());
    } else if (f != nullptr) {
        gradEps = static_cast<double>(f->epsilon());
    }
    set1f("uGradEps", static_cast<float>(gradEps));
    set1f("uGradScale", gpuFeatures ? m_gpuFeatures->gradientScale()
                                    : (f != nullptr ? f->gradientScale() : 0.0f));
    set1i("uHasGradient", gradTex != 0 || gradSnormTex != 0 ? 1 : 0);
    set1i("uHasMask", maskTex != 0 ? 1 : 0);
    set1i("uHasLabels", labelsUsable ? 1 : 0);
    const int skipOn[2] = {skipTex != 0 && skipKey.contextSkips ? 1 : 0,
                           skipTex != 0 && skipKey.focalSkips ? 1 : 0};
    glUniform1iv(loc("uSkip"), 2, skipOn);
    set1i("uBrickSize", skipUsable ? in.bricks->brickSize() : 8);
    glUniform3i(loc("uBrickCounts"), bc.x, bc.y, bc.z);

    const ContextSettings& c = s.context;
    set1i("uContextMode", static_cast<int>(c.mode));
    set1i("uFront", static_cast<int>(resolveFront(c.mode, c.front)));
    set1f("uGhost", c.ghostFactor);
    set1i("uContextShading", c.shading ? 1 : 0);
    set1f("uKn", c.boundary.kn);
    set1f("uKs", c.boundary.ks);
    set1f("uSilN", c.boundary.n);
    set1i("uSoftMask", c.boundary.softMask ? 1 : 0);
    set1f("uDmipKd", c.dmip.kd);
    set1i("uDmipMagnitude", dmipMagnitude ? 1 : 0);
    set1f("uDmipLo", c.dmip.windowLoHu);
    set1f("uDmipHi", c.dmip.windowHiHu);
    set1f("uDmipOpacity", c.dmip.opacityScale);
    set3f("uDmipColourLo", c.dmip.colourLo);
    set3f("uDmipColourHi", c.dmip.colourHi);
    set1i("uFocalOn", shape != nullptr ? 1 : 0);
    set1i("uFocalMode", static_cast<int>(s.focal.mode));
    set1i("uFocalShading", s.focal.shading ? 1 : 0);
    set1f("uMipOpacity", s.focal.mip.opacityScale);
    const float hRef[2] = {ctxTf.hRefMm > 0.0f ? ctxTf.hRefMm : 1.0f,
                           focTf.hRefMm > 0.0f ? focTf.hRefMm : 1.0f};
    glUniform1fv(loc("uHRef"), 2, hRef);
    if (shape != nullptr) {
        set1i("uShapeKind", static_cast<int>(shape->kind()));
        const auto* wedge = std::get_if<Wedge>(&shape->params());
        set1i("uWedgePrism", wedge != nullptr && wedge->profile == WedgeProfile::Prism ? 1 : 0);
        set3d("uShapeCentre", shape->pose().centreMm);
        setM3d("uShapeLocalFromWorld", shape->localFromWorld());
        set3d("uShapeInvHalf", shape->unitScale());
        set1d("uWedgeCos", shape->wedgeHalfCos());
        set1d("uWedgeSin", shape->wedgeHalfSin());
    }
    // integrate/iso.cpp IsoSide: |f_float - f_double| <= band, from the value range and extent.
    {
        const float isoValue[2] = {c.iso.valueHu, s.focal.iso.valueHu};
        const float isoOpacity[2] = {c.iso.opacity, s.focal.iso.opacity};
        glUniform1fv(loc("uIsoValue"), 2, isoValue);
        glUniform1fv(loc("uIsoOpacity"), 2, isoOpacity);
        const float isoColour[6] = {c.iso.colour.x,       c.iso.colour.y,
                                    c.iso.colour.z,       s.focal.iso.colour.x,
                                    s.focal.iso.colour.y, s.focal.iso.colour.z};
        glUniform3fv(loc("uIsoColour"), 2, isoColour);
        const double lo = static_cast<double>(vol.minValue());
        const double hi = static_cast<double>(vol.maxValue());
        const double u = 0x1p-24;
        const double extent = static_cast<double>(n.x) + n.y + n.z + 3.0;
        const double m = std::fmax(std::fabs(lo), std::fabs(hi));
        set1f("uIsoBand", static_cast<float>(2.0 * (u * extent * (hi - lo) + 15.0 * u * m)));
        set1d("uIsoTolIndex", 1e-4);
    }
    set1i("uDebug", s.debug == DebugView::Depth               ? 1
                    : s.debug == DebugView::GradientMagnitude ? 2
                    : s.debug == DebugView::Mask              ? 3
                                                              : 0);
    const float maxMag = in.features != nullptr ? in.features->maxMagnitude() : 0.0f;
    set1d("uInvMaxMagnitude", maxMag > 0.0f ? 1.0 / static_cast<double>(maxMag) : 1.0);
    const LightingSettings& l = s.lighting;
    set1f("uAmbient", l.ambient);
    set1f("uDiffuse", l.diffuse);
    set1f("uSpecular", l.specular);
    set1f("uShininess", l.shininess);
    checkGl("setting the ray caster's uniforms");

    auto bind = [](GLuint unit, GLuint tex, GLuint dummy) {
        glActiveTexture(GL_TEXTURE0 + unit);
        glBindTexture(GL_TEXTURE_3D, tex != 0 ? tex : dummy);
    };
    bind(0, t.volumeI, t.dummyI);
    bind(1, t.volumeF, t.dummyF);
    bind(2, maskTex, t.dummyU);
    bind(3, gradTex, t.dummyI);
    bind(4, t.labels, t.dummyI);
    bind(5, skipTex, t.dummyU);
    bind(6, skipTex, t.dummyU);
    bind(7, t.magnitude, t.dummyF);
    bind(8, gradSnormTex, t.dummyF);
    glBindImageTexture(0, t.out, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    glBindImageTexture(1, t.depth, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_R32F);
    set1i("uWriteDepth", image.hasDepth() ? 1 : 0);
    stats.setupMs = msSince(t0);
    const auto tTrace = std::chrono::steady_clock::now();
    glDispatchCompute(static_cast<GLuint>((rw + 7) / 8), static_cast<GLuint>((rh + 7) / 8), 1);
    glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);
    std::vector<float> pixels(static_cast<std::size_t>(rw) * static_cast<std::size_t>(rh) * 4);
    glBindTexture(GL_TEXTURE_2D, t.out);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glGetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_FLOAT, pixels.data());
    std::vector<float> depth;
    if (image.hasDepth()) {
        depth.resize(static_cast<std::size_t>(rw) * static_cast<std::size_t>(rh));
        glBindTexture(GL_TEXTURE_2D, t.depth);
        glGetTexImage(GL_TEXTURE_2D, 0, GL_RED, GL_FLOAT, depth.data());
    }
    checkGl("running the ray caster");
    stats.traceMs = msSince(tTrace);
    if (image.hasDepth()) {
        for (int y = 0; y < rh; ++y) {
            for (int x = 0; x < rw; ++x) {
                image.depthAt(region.x0 + x, region.y0 + y) =
                    depth[static_cast<std::size_t>(y) * static_cast<std::size_t>(rw) +
                          static_cast<std::size_t>(x)];
            }
        }
    }
    for (int y = 0; y < rh; ++y) {
        for (int x = 0; x < rw; ++x) {
            const float* p = &pixels[(static_cast<std::size_t>(y) * static_cast<std::size_t>(rw) +
                                      static_cast<std::size_t>(x)) *
                                     4];
            image.at(region.x0 + x, region.y0 + y) = vec4(p[0], p[1], p[2], p[3]);
        }
    }
    // The focal outline: a 2D pass over the read-back pixels with the CPU's own rim (the
    // footprint's exact ray test, focal/focal_footprint.h) and blend (CpuRenderer's overOutline).
    const int outlineRadius = outlineRadiusPx(s.focal.outlineWidthPx);
    if (shape != nullptr && outlineRadius > 0) {
        const PixelMask rim = outlineRim(
            focalFootprint(shape, *in.camera, image.width(), image.height(), outlineRadius),
            image.width(), image.height(), s.focal.outlineWidthPx);
        const float a = outlineOpacity(s.focal.outlineWidthPx);
        const vec3 oc = s.focal.outlineColour;
        const vec4 o(a * oc.x, a * oc.y, a * oc.z, a);
        const float keep = 1.0f - o.w;
        for (int y = region.y0; y < region.y1; ++y) {
            for (int x = region.x0; x < region.x1; ++x) {
                if (rim.test(x, y)) {
                    const vec4 q = image.at(x, y);
                    image.at(x, y) = vec4(o.x + keep * q.x, o.y + keep * q.y, o.z + keep * q.z,
                                          std::fmin(o.w + keep * q.w, 1.0f));
                }
            }
        }
    }
    stats.frameMs = msSince(t0);
}

}  // namespace focal::gl
