// Screenshot of the current GL back buffer to PNG (the scripted GUI tests).
// Read before glfwSwapBuffers; rows are flipped on write because GL's origin is bottom-left.
// METHOD: none. RGB, 8 bits per channel.
#pragma once

#include <string>

namespace focal::app {

// Empty on success, otherwise the reason (naming the file).
std::string writeBackBufferPng(const std::string& path, int width, int height);

}  // namespace focal::app
