// Back buffer -> PNG through stb_image_write (libstb holds the implementation: TOOLCHAIN §1, so
// STB_IMAGE_WRITE_IMPLEMENTATION is not defined here). Pack alignment 1 for any width.
// METHOD: none.
#include "app/gui/screenshot.h"

#include <stb_image_write.h>

#include <cstddef>
#include <vector>

#include "app/gui/gl.h"

namespace focal::app {

std::string writeBackBufferPng(const std::string& path, int width, int height) {
    if (width <= 0 || height <= 0) {
        return path + ": nothing to capture (framebuffer is " + std::to_string(width) + "x" +
               std::to_string(height) + ")";
    }
    std::vector<unsigned char> rgb(static_cast<std::size_t>(width) *
                                   static_cast<std::size_t>(height) * 3);
    glFinish();
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, rgb.data());
    stbi_flip_vertically_on_write(1);
    const int ok = stbi_write_png(path.c_str(), width, height, 3, rgb.data(), width * 3);
    stbi_flip_vertically_on_write(0);
    if (ok == 0) {
        return path + ": cannot write the PNG (check that the folder exists and is writable)";
    }
    return "";
}

}  // namespace focal::app
