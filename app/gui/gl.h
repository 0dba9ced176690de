// The one include order for GL code in the GUI: epoxy first, then GLFW without its own GL header.
// TOOLCHAIN §1: the ImGui OpenGL3 backend has its own loader and coexists with epoxy.
// METHOD: none.
#pragma once

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
