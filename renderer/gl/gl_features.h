// GlFeatureBuilder: the feature volumes of METHOD §2 as compute passes on the GL context,
// smoothing, the world gradient and |g|, the NMS boundary mask and the int16 gradient the ray
// caster reads. Choices: tau (percentile) and hysteresis run on the host on the read-back |g| and
// mask (exact).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "renderer/core/volume.h"
#include "renderer/features/feature_volumes.h"
#include "renderer/gl/gl_context.h"

namespace focal::gl {

class GlFeatureBuilder {
public:
    // Compiles the passes; throws GlError with the driver's log.
    explicit GlFeatureBuilder(GlContext& context);
    ~GlFeatureBuilder();
    GlFeatureBuilder(const GlFeatureBuilder&) = delete;
    GlFeatureBuilder& operator=(const GlFeatureBuilder&) = delete;

    // Why these settings are not built on the GPU (the CPU builds them), or empty.
    static std::string unsupported(const Volume& volume, const FeatureSettings& settings);
    // Builds |g| and the world gradient when the volume, sigma or operator changed since the last
    // call, then the mask for tau / hysteresis: a tau change reruns only the mask pass.
    // Throws GlError on a GL failure and std::invalid_argument for unsupported settings.
    void build(const Volume& volume, const FeatureSettings& settings);

    // Read back after build(): |g| per voxel (value/mm) and the mask (0/1), x fastest.
    const std::vector<float>& magnitude() const { return m_magnitude; }
    const std::vector<std::uint8_t>& mask() const { return m_mask; }
    float tauAbsolute() const { return m_tau; }
    float tauLowAbsolute() const { return m_tauLow; }  // == tauAbsolute() without hysteresis
    // TauMode::Auto: the noise estimate behind tau (value, value/mm per value); 0 otherwise.
    float noiseSigma() const { return m_noiseSigma; }
    float noiseGain() const { return m_noiseGain; }
    float epsilon() const { return m_epsilon; }
    float gradientScale() const { return m_gradScale; }  // value/mm per int16 step
    // Textures for GlRenderer: the mask (R8UI) and the int16 world gradient (RGBA16I).
    unsigned maskTexture() const { return m_maskTex; }
    unsigned gradientTexture() const { return m_quantTex; }
    // Identity of the volume the textures were built from (its content hash).
    std::uint64_t volumeHash() const { return m_volumeHash; }
    // How many times the gradient pass ran (a tau change must not add one).
    int gradientBuilds() const { return m_gradientBuilds; }
    double gradientMs() const { return m_gradientMs; }
    double maskMs() const { return m_maskMs; }

private:
    void buildGradient(const Volume& volume, const FeatureSettings& settings);
    void buildMask(const Volume& volume, const FeatureSettings& settings);

    GlContext& m_context;
    unsigned m_smooth = 0, m_gradient = 0, m_nms = 0, m_quantise = 0;  // programs
    unsigned m_sourceTex = 0, m_smoothTex[2] = {0, 0}, m_gradTex = 0, m_maskTex = 0, m_quantTex = 0;
    std::uint64_t m_volumeHash = 0;
    bool m_haveGradient = false;
    double m_sigmaMm = -1.0;
    GradientOperator m_operator = GradientOperator::ZuckerHummel;
    std::vector<float> m_magnitude;
    std::vector<std::uint8_t> m_mask;
    float m_tau = 0.0f, m_tauLow = 0.0f, m_epsilon = 0.0f, m_gradScale = 0.0f;
    float m_noiseSigma = 0.0f, m_noiseGain = 0.0f;
    int m_gradientBuilds = 0;
    double m_gradientMs = 0.0, m_maskMs = 0.0;
};

}  // namespace focal::gl
