// GlSkipTables: the brick summaries as an RGBA32F texture, the TF's positive ranges as a storage
// buffer, one visibility pass and three separable distance passes (METHOD §7, docs/GL.md).
// Choices: the passes ping-pong between two RG8UI textures; the result equals brickSkipDistances.
#include "renderer/gl/gl_skip.h"

#include <epoxy/gl.h>

#include <array>
#include <limits>
#include <string>

#include "renderer/gl/gl_util.h"

namespace focal::gl {

extern const char* const kSkipShaderSource;  // shaders/skip.comp.glsl, embedded by CMake

namespace {

bool sameRanges(const std::vector<ValueRange>& a, const std::vector<ValueRange>& b) {
    if (a.size() != b.size()) {
        return false;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        // Bitwise: a range end may be an infinity, never NaN.
        if (!(a[i].lo == b[i].lo && a[i].hi == b[i].hi)) {
            return false;
        }
    }
    return true;
}

GLuint brickTexture(const ivec3& n, GLuint existing) {
    GLuint t = existing;
    if (t == 0) {
        glGenTextures(1, &t);
    }
    glBindTexture(GL_TEXTURE_3D, t);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAX_LEVEL, 0);
    glTexImage3D(GL_TEXTURE_3D, 0, GL_RG8UI, n.x, n.y, n.z, 0, GL_RG_INTEGER, GL_UNSIGNED_BYTE,
                 nullptr);
    return t;
}

}  // namespace

bool SkipTablesKey::operator==(const SkipTablesKey& o) const {
    return contextSkips == o.contextSkips && focalSkips == o.focalSkips && dmip == o.dmip &&
           dmipLoHu == o.dmipLoHu && needMask == o.needMask && grid == o.grid &&
           sameRanges(contextRanges, o.contextRanges) && sameRanges(focalRanges, o.focalRanges);
}

SkipTablesKey skipTablesKey(const BrickGrid& grid, const RenderSettings& s,
                            const TransferFunction& contextTf, const TransferFunction& focalTf,
                            bool focalShape, bool dmipOfMagnitude) {
    SkipTablesKey k;
    const ContextMode mode = s.context.mode;
    k.contextSkips =
        mode == ContextMode::Boundary || mode == ContextMode::Dvr || mode == ContextMode::Dmip;
    k.focalSkips = focalShape && s.focal.mode == FocalMode::Dvr;
    if (!k.contextSkips && !k.focalSkips) {
        return k;  // no table: the grid is not held
    }
    k.grid = grid;
    k.dmip = mode == ContextMode::Dmip;
    k.dmipLoHu = !k.dmip           ? 0.0f
                 : dmipOfMagnitude ? -std::numeric_limits<float>::infinity()
                                   : s.context.dmip.windowLoHu;
    k.needMask = mode == ContextMode::Boundary && grid.hasMask();
    if (k.contextSkips && !k.dmip) {
        k.contextRanges = TfLut(contextTf).positiveRanges();
    }
    if (k.focalSkips) {
        k.focalRanges = TfLut(focalTf).positiveRanges();
    }
    return k;
}

GlSkipTables::GlSkipTables(GlContext& context) : m_context(context) {
    m_context.makeCurrent();
    auto program = [](int pass) {
        return compileProgram(
            std::string("#define FOCAL_PASS ") + std::to_string(pass) + "\n" + kSkipShaderSource,
            "the GL skip tables (skip.comp.glsl)");
    };
    m_visibility = program(1);
    try {
        m_distance = program(2);
    } catch (...) {
        glDeleteProgram(m_visibility);
        throw;
    }
    glGenBuffers(1, &m_ranges);
    checkGl("GL skip tables set-up");
}

GlSkipTables::~GlSkipTables() {
    m_context.makeCurrent();
    for (GLuint* t : {&m_bricks, &m_table, &m_scratch}) {
        deleteTexture(*t);
    }
    glDeleteBuffers(1, &m_ranges);
    glDeleteProgram(m_visibility);
    glDeleteProgram(m_distance);
}

void GlSkipTables::update(const SkipTablesKey& key) {
    if (m_haveKey && key == m_key) {
        return;
    }
    m_haveKey = false;
    m_context.makeCurrent();
    const BrickGrid& g = key.grid;
    const ivec3 n = g.brickCounts();
    if ((!key.contextSkips && !key.focalSkips) || g.empty()) {
        deleteTexture(m_table);
        deleteTexture(m_scratch);
        m_key = key;
        m_haveKey = true;
        return;
    }
    if (!m_haveGrid || !(g == m_uploadedGrid) || m_table == 0) {
        std::vector<std::array<float, 4>> info(static_cast<std::size_t>(g.brickCount()));
        for (int id = 0; id < g.brickCount(); ++id) {
            const BrickInfo& b = g.brick(id);
            info[static_cast<std::size_t>(id)] = {
                b.minValue, b.maxValue,
                static_cast<float>((b.anyMask ? 1 : 0) | (b.allFinite ? 2 : 0)), 0.0f};
        }
        deleteTexture(m_bricks);
        m_haveGrid = false;
        m_bricks = texture3d(GL_RGBA32F, n.x, n.y, n.z, GL_RGBA, GL_FLOAT, info.data(), 4,
                             "uploading the brick summaries");
        deleteTexture(m_table);
        deleteTexture(m_scratch);
        m_table = brickTexture(n, 0);
        m_scratch = brickTexture(n, 0);
        checkGl("allocating the skip tables");
        m_uploadedGrid = g;
        m_haveGrid = true;
    }
    std::vector<ValueRange> ranges = key.contextRanges;
    ranges.insert(ranges.end(), key.focalRanges.begin(), key.focalRanges.end());
    std::vector<std::array<float, 2>> packed(ranges.empty() ? 1 : ranges.size(), {0.0f, 0.0f});
    for (std::size_t i = 0; i < ranges.size(); ++i) {
        packed[i] = {ranges[i].lo, ranges[i].hi};
    }
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, m_ranges);
    glBufferData(GL_SHADER_STORAGE_BUFFER,
                 static_cast<GLsizeiptr>(packed.size() * sizeof(packed[0])), packed.data(),
                 GL_STREAM_DRAW);
    // Binding 5: the ray caster's TF buffers (1-4) stay bound.
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, m_ranges);
    const GLuint gx = static_cast<GLuint>((n.x + 3) / 4);
    const GLuint gy = static_cast<GLuint>((n.y + 3) / 4);
    const GLuint gz = static_cast<GLuint>((n.z + 3) / 4);

    // Visibility into the scratch texture, then x into the table, y into scratch, z into table.
    glUseProgram(m_visibility);
    glUniform3i(glGetUniformLocation(m_visibility, "uCounts"), n.x, n.y, n.z);
    glUniform1i(glGetUniformLocation(m_visibility, "uContextRanges"),
                static_cast<GLint>(key.contextRanges.size()));
    glUniform1i(glGetUniformLocation(m_visibility, "uFocalRanges"),
                static_cast<GLint>(key.focalRanges.size()));
    glUniform1i(glGetUniformLocation(m_visibility, "uDmip"), key.dmip ? 1 : 0);
    glUniform1f(glGetUniformLocation(m_visibility, "uDmipLo"), key.dmipLoHu);
    glUniform1i(glGetUniformLocation(m_visibility, "uNeedMask"), key.needMask ? 1 : 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_3D, m_bricks);
    glBindImageTexture(0, m_scratch, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RG8UI);
    glDispatchCompute(gx, gy, gz);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);

    glUseProgram(m_distance);
    glUniform3i(glGetUniformLocation(m_distance, "uCounts"), n.x, n.y, n.z);
    const std::array<GLuint, 3> from = {m_scratch, m_table, m_scratch};
    const std::array<GLuint, 3> to = {m_table, m_scratch, m_table};
    for (int axis = 0; axis < 3; ++axis) {
        glUniform1i(glGetUniformLocation(m_distance, "uAxis"), axis);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_3D, from[static_cast<std::size_t>(axis)]);
        glBindImageTexture(0, to[static_cast<std::size_t>(axis)], 0, GL_TRUE, 0, GL_WRITE_ONLY,
                           GL_RG8UI);
        glDispatchCompute(gx, gy, gz);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    }
    checkGl("computing the skip tables");
    m_key = key;
    m_haveKey = true;
    ++m_builds;
}

std::vector<std::uint8_t> GlSkipTables::readBack() const {
    if (m_table == 0) {
        return {};
    }
    m_context.makeCurrent();
    const ivec3 n = m_uploadedGrid.brickCounts();
    std::vector<std::uint8_t> out(static_cast<std::size_t>(n.x) * static_cast<std::size_t>(n.y) *
                                  static_cast<std::size_t>(n.z) * 2);
    glBindTexture(GL_TEXTURE_3D, m_table);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTexImage(GL_TEXTURE_3D, 0, GL_RG_INTEGER, GL_UNSIGNED_BYTE, out.data());
    checkGl("reading the skip tables back");
    return out;
}

}  // namespace focal::gl
