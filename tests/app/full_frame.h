// Test helper of the app tests: the first full-quality frame a RenderService delivers for a request
// (the workbench's path from request to picture; RenderService is app/core/render_service.h).
// Fails the test when none arrives within 60 s.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <optional>
#include <thread>

#include "app/core/render_service.h"

namespace focal::test {

inline app::RenderedFrame waitForFullFrame(app::RenderService& service, app::RenderRequest r) {
    const std::uint64_t serial = service.request(std::move(r));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
        if (std::optional<app::RenderedFrame> f = service.takeFrame()) {
            if (f->serial == serial && f->downscale == 1) {
                return *f;
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ADD_FAILURE() << "no full-quality frame within 60 s: " << service.lastError();
    return {};
}

}  // namespace focal::test
