// ChangeSet (METHOD §7): a request vs the last rendered one is nothing, focal-only (old and new
// drawn shape) or everything. Choices: camera, size, volume, labels, context, sampling, features,
// light, skip, debug view or context TF -> everything; the background alone -> nothing.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "app/core/render_service.h"
#include "renderer/classify/transfer_function.h"
#include "renderer/focal/focal_shape.h"

namespace focal::app {

enum class ChangeKind : std::uint8_t {
    Nothing,    // the same pixels (at most the background they are composited over changed)
    FocalOnly,  // only pixels whose rays meet oldShape or newShape change
    Everything,
};
std::string_view toString(ChangeKind k);  // "nothing", "focal", "everything"

struct ChangeSet {
    ChangeKind kind = ChangeKind::Everything;
    // FocalOnly: the focal shape each request draws (nullopt: no focal region, e.g. disabled).
    std::optional<FocalShape> oldShape;
    std::optional<FocalShape> newShape;
    // The first setting found changed for Everything ("camera", "context", ...), "" otherwise.
    std::string reason;
};

// The shape a request's frames draw: the scene's shape when focal.enabled and it is not empty.
std::optional<FocalShape> drawnShape(const RenderRequest& r);

ChangeSet diffRequests(const RenderRequest& before, const RenderRequest& after);

}  // namespace focal::app
