// GlFeatureBuilder: smoothing, gradient and |g|, NMS and quantisation as compute passes
// (shaders/features.comp.glsl), keyed so that a tau change reruns the mask pass alone (METHOD §2,
// §7). Choices: epsilon, tau (exact percentile) and hysteresis on the host, as features/ does.
#include "renderer/gl/gl_features.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "renderer/features/boundary_mask.h"
#include "renderer/features/gradient.h"
#include "renderer/features/noise_estimate.h"
#include "renderer/features/smoothing.h"
#include "renderer/gl/gl_util.h"

namespace focal::gl {

extern const char* const kFeaturesShaderSource;  // shaders/features.comp.glsl, embedded by CMake

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

GLuint passProgram(int pass, const char* name) {
    return compileProgram(
        std::string("#define FOCAL_PASS ") + std::to_string(pass) + "\n" + kFeaturesShaderSource,
        name);
}

void dispatchVolume(const ivec3& n) {
    glDispatchCompute(static_cast<GLuint>((n.x + 7) / 8), static_cast<GLuint>((n.y + 7) / 8),
                      static_cast<GLuint>(n.z));
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT |
                    GL_TEXTURE_UPDATE_BARRIER_BIT);
}

GLuint storage3d(GLenum internal, const ivec3& n, const char* what) {
    GLuint t = 0;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_3D, t);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexStorage3D(GL_TEXTURE_3D, 1, internal, n.x, n.y, n.z);
    checkGl(what);
    return t;
}

}  // namespace

GlFeatureBuilder::GlFeatureBuilder(GlContext& context) : m_context(context) {
    m_context.makeCurrent();
    m_smooth = passProgram(1, "the GL smoothing pass (features.comp.glsl)");
    m_gradient = passProgram(2, "the GL gradient pass (features.comp.glsl)");
    m_nms = passProgram(3, "the GL boundary-mask pass (features.comp.glsl)");
    m_quantise = passProgram(4, "the GL gradient quantisation pass (features.comp.glsl)");
}

GlFeatureBuilder::~GlFeatureBuilder() {
    m_context.makeCurrent();
    for (GLuint* t :
         {&m_sourceTex, &m_smoothTex[0], &m_smoothTex[1], &m_gradTex, &m_maskTex, &m_quantTex}) {
        deleteTexture(*t);
    }
    for (GLuint p : {m_smooth, m_gradient, m_nms, m_quantise}) {
        if (p != 0) {
            glDeleteProgram(p);
        }
    }
}

std::string GlFeatureBuilder::unsupported(const Volume& volume, const FeatureSettings& s) {
    if (volume.voxelType() != VoxelType::Int16) {
        return "float volumes (their non-finite voxels are sanitised on the host)";
    }
    const dvec3 sp = volume.geometry().spacingMm;
    for (int a = 0; a < 3; ++a) {
        if (gaussianKernel(s.sigmaMm > 0.0 ? s.sigmaMm / sp[a] : 0.0).size() > 63) {
            return "sigma over 10 voxels (more than 63 taps)";
        }
    }
    return {};
}

void GlFeatureBuilder::build(const Volume& volume, const FeatureSettings& s) {
    if (const std::string why = unsupported(volume, s); !why.empty()) {
        throw std::invalid_argument("GPU features: " + why);
    }
    m_context.makeCurrent();
    const bool sameGradient = m_haveGradient && m_volumeHash == volume.contentHash() &&
                              m_sigmaMm == s.sigmaMm && m_operator == s.gradientOperator;
    if (!sameGradient) {
        buildGradient(volume, s);
    }
    buildMask(volume, s);
}

void GlFeatureBuilder::buildGradient(const Volume& volume, const FeatureSettings& s) {
    const auto t0 = Clock::now();
    m_haveGradient = false;
    const ivec3 n = volume.dims();
    deleteTexture(m_sourceTex);
    m_sourceTex = texture3d(GL_R16I, n.x, n.y, n.z, GL_RED_INTEGER, GL_SHORT,
                            volume.int16Voxels().data(), 2, "uploading the volume for features");
    // Smoothing: one pass per axis with more than one tap, x then y then z (features/smoothing).
    GLuint source = m_sourceTex;
    bool sourceIsInt = true;
    const dvec3 sp = volume.geometry().spacingMm;
    int ping = 0;
    for (int a = 0; a < 3; ++a) {
        const std::vector<float> taps = gaussianKernel(s.sigmaMm > 0.0 ? s.sigmaMm / sp[a] : 0.0);
        if (taps.size() <= 1) {
            continue;
        }
        if (m_smoothTex[ping] == 0) {
            m_smoothTex[ping] = storage3d(GL_R32F, n, "allocating the smoothed field");
        }
        glUseProgram(m_smooth);
        glUniform3i(glGetUniformLocation(m_smooth, "uDims"), n.x, n.y, n.z);
        glUniform1i(glGetUniformLocation(m_smooth, "uSourceIsInt"), sourceIsInt ? 1 : 0);
        glUniform1i(glGetUniformLocation(m_smooth, "uAxis"), a);
        glUniform1i(glGetUniformLocation(m_smooth, "uRadius"), static_cast<int>(taps.size() / 2));
        glUniform1fv(glGetUniformLocation(m_smooth, "uTaps"), static_cast<GLsizei>(taps.size()),
                     taps.data());
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_3D, sourceIsInt ? source : 0);
        glActiveTexture(GL_TEXTURE1);
        glBindTexture(GL_TEXTURE_3D, sourceIsInt ? 0 : source);
        glBindImageTexture(0, m_smoothTex[ping], 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R32F);
        dispatchVolume(n);
        source = m_smoothTex[ping];
        sourceIsInt = false;
        ping = 1 - ping;
    }
    checkGl("smoothing on the GPU");
    if (m_gradTex == 0 || m_volumeHash != volume.contentHash()) {
        deleteTexture(m_gradTex);
        deleteTexture(m_quantTex);
        deleteTexture(m_maskTex);
        m_gradTex = storage3d(GL_RGBA32F, n, "allocating the gradient");
        m_quantTex = storage3d(GL_RGBA16I, n, "allocating the int16 gradient");
        m_maskTex = storage3d(GL_R8UI, n, "allocating the boundary mask");
    }
    glUseProgram(m_gradient);
    glUniform3i(glGetUniformLocation(m_gradient, "uDims"), n.x, n.y, n.z);
    glUniform1i(glGetUniformLocation(m_gradient, "uSourceIsInt"), sourceIsInt ? 1 : 0);
    const std::array<float, 3> c = gradientWeightClasses(s.gradientOperator);
    glUniform3f(glGetUniformLocation(m_gradient, "uWeights"), c[0], c[1], c[2]);
    const mat3 worldFromIndex(glm::transpose(volume.indexFromWorldLinear()));
    glUniformMatrix3fv(glGetUniformLocation(m_gradient, "uWorldFromIndex"), 1, GL_FALSE,
                       &worldFromIndex[0][0]);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_3D, sourceIsInt ? source : 0);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_3D, sourceIsInt ? 0 : source);
    glBindImageTexture(0, m_gradTex, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    dispatchVolume(n);
    checkGl("the gradient pass");

    // |g| back to the host: its maximum (the int16 scale), epsilon and the exact percentile.
    std::vector<float> rgba(volume.voxelCount() * 4);
    glBindTexture(GL_TEXTURE_3D, m_gradTex);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glGetTexImage(GL_TEXTURE_3D, 0, GL_RGBA, GL_FLOAT, rgba.data());
    checkGl("reading |g| back");
    m_magnitude.resize(volume.voxelCount());
    float maxMag = 0.0f;
    for (std::size_t i = 0; i < m_magnitude.size(); ++i) {
        m_magnitude[i] = rgba[4 * i + 3];
        maxMag = std::max(maxMag, m_magnitude[i]);
    }
    const double range = static_cast<double>(volume.maxValue()) - volume.minValue();
    const double eps = 1e-6 * range / volume.minSpacingMm();  // METHOD §2, as feature_volumes.cpp
    m_epsilon = std::isfinite(eps) && eps > 0.0 ? static_cast<float>(std::min(eps, 1e30)) : 0.0f;
    m_gradScale = maxMag > 0.0f ? maxMag / 32767.0f : 0.0f;

    glUseProgram(m_quantise);
    glUniform3i(glGetUniformLocation(m_quantise, "uDims"), n.x, n.y, n.z);
    glUniform1f(glGetUniformLocation(m_quantise, "uInvScale"),
                m_gradScale > 0.0f ? 1.0f / m_gradScale : 0.0f);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_3D, m_gradTex);
    glBindImageTexture(0, m_quantTex, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16I);
    dispatchVolume(n);
    checkGl("the gradient quantisation pass");

    m_volumeHash = volume.contentHash();
    m_sigmaMm = s.sigmaMm;
    m_operator = s.gradientOperator;
    m_haveGradient = true;
    ++m_gradientBuilds;
    m_gradientMs = msSince(t0);
}

void GlFeatureBuilder::buildMask(const Volume& volume, const FeatureSettings& s) {
    const auto t0 = Clock::now();
    const ivec3 n = volume.dims();
    auto resolve = [&](double tau) {
        double t = tau;
        if (s.tauMode == TauMode::Percentile) {
            t = exactPercentile(m_magnitude.data(), m_magnitude.size(), m_epsilon, tau, {});
        }
        if (!(t > 0.0) || !std::isfinite(t)) {
            return 0.0f;
        }
        return static_cast<float>(
            std::min(t, static_cast<double>(std::numeric_limits<float>::max())));
    };
    // Auto: the host-side noise estimate's tau (features/noise_estimate.h), as the CPU takes it.
    const AutoTau automatic = s.tauMode == TauMode::Auto ? autoTau(volume, s) : AutoTau{};
    const double tauWanted = s.tauMode == TauMode::Auto ? automatic.tauHigh : s.tau;
    const double tauLowWanted = s.tauMode == TauMode::Auto ? automatic.tauLow : s.tauLow;
    const float tauHigh = resolve(tauWanted);
    const float tauLow = s.hysteresis ? std::min(resolve(tauLowWanted), tauHigh) : tauHigh;
    m_noiseSigma = static_cast<float>(automatic.noise.sigma);
    m_noiseGain = static_cast<float>(automatic.gainPerMm);
    m_tauLow = tauLow;
    glUseProgram(m_nms);
    glUniform3i(glGetUniformLocation(m_nms, "uDims"), n.x, n.y, n.z);
    const mat3 indexFromWorld(volume.indexFromWorldLinear());
    glUniformMatrix3fv(glGetUniformLocation(m_nms, "uIndexFromWorld"), 1, GL_FALSE,
                       &indexFromWorld[0][0]);
    glUniform1f(glGetUniformLocation(m_nms, "uTau"), tauLow);
    glUniform1f(glGetUniformLocation(m_nms, "uEpsilon"), m_epsilon);
    glUniform1f(glGetUniformLocation(m_nms, "uDelta"), kNmsDelta);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_3D, m_gradTex);
    glBindImageTexture(0, m_maskTex, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R8UI);
    dispatchVolume(n);
    m_mask.resize(volume.voxelCount());
    glBindTexture(GL_TEXTURE_3D, m_maskTex);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTexImage(GL_TEXTURE_3D, 0, GL_RED_INTEGER, GL_UNSIGNED_BYTE, m_mask.data());
    checkGl("the boundary-mask pass");
    if (s.hysteresis) {
        applyHysteresis(m_mask.data(), m_magnitude.data(), n, tauHigh);
        glBindTexture(GL_TEXTURE_3D, m_maskTex);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, n.x, n.y, n.z, GL_RED_INTEGER, GL_UNSIGNED_BYTE,
                        m_mask.data());
        checkGl("uploading the hysteresis mask");
    }
    m_tau = tauHigh;
    m_maskMs = msSince(t0);
}

}  // namespace focal::gl
