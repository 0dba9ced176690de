// What a transfer function's classification reads, listed once (renderingFields, METHOD §3): a
// change of any field on that list changes both sameForRendering and transferFunctionHash, and a
// change of a name changes neither. One edit per field the list visits, so a new field needs one.
#include <gtest/gtest.h>

#include <cstddef>
#include <functional>
#include <utility>
#include <vector>

#include "renderer/cache/context_cache.h"
#include "renderer/classify/transfer_function.h"

namespace focal {
namespace {

// One control point and one object, so that each field the list visits appears once.
TransferFunction baseTf() {
    TransferFunction tf;
    tf.name = "base";
    tf.points = {TfPoint{120.0f, vec3(0.2f, 0.3f, 0.4f), 0.5f}};
    TfObject o;
    o.name = "liver";
    o.kind = TfObjectKind::HuInterval;
    o.loHu = 40.0f;
    o.hiHu = 80.0f;
    o.softEdgeHu = 5.0f;
    o.label = 3;
    o.colour = vec3(0.5f, 0.6f, 0.7f);
    o.opacity = 0.4f;
    o.enabled = true;
    tf.objects = {o};
    tf.outside = OutsideObjects::BaseTf;
    tf.hRefMm = 1.0f;
    return tf;
}

TEST(TfRenderingFields, EveryFieldChangesBothTheEqualityAndTheHash) {
    using Edit = std::function<void(TransferFunction&)>;
    const std::vector<std::pair<const char*, Edit>> edits = {
        {"points.size", [](TransferFunction& t) { t.points.push_back(t.points.back()); }},
        {"points[0].valueHu", [](TransferFunction& t) { t.points[0].valueHu = 121.0f; }},
        {"points[0].colour.x", [](TransferFunction& t) { t.points[0].colour.x = 0.21f; }},
        {"points[0].colour.y", [](TransferFunction& t) { t.points[0].colour.y = 0.31f; }},
        {"points[0].colour.z", [](TransferFunction& t) { t.points[0].colour.z = 0.41f; }},
        {"points[0].alpha", [](TransferFunction& t) { t.points[0].alpha = 0.51f; }},
        {"objects.size", [](TransferFunction& t) { t.objects.push_back(t.objects.back()); }},
        {"objects[0].kind", [](TransferFunction& t) { t.objects[0].kind = TfObjectKind::Label; }},
        {"objects[0].loHu", [](TransferFunction& t) { t.objects[0].loHu = 41.0f; }},
        {"objects[0].hiHu", [](TransferFunction& t) { t.objects[0].hiHu = 81.0f; }},
        {"objects[0].softEdgeHu", [](TransferFunction& t) { t.objects[0].softEdgeHu = 6.0f; }},
        {"objects[0].label", [](TransferFunction& t) { t.objects[0].label = 4; }},
        {"objects[0].colour.x", [](TransferFunction& t) { t.objects[0].colour.x = 0.51f; }},
        {"objects[0].colour.y", [](TransferFunction& t) { t.objects[0].colour.y = 0.61f; }},
        {"objects[0].colour.z", [](TransferFunction& t) { t.objects[0].colour.z = 0.71f; }},
        {"objects[0].opacity", [](TransferFunction& t) { t.objects[0].opacity = 0.41f; }},
        {"objects[0].enabled", [](TransferFunction& t) { t.objects[0].enabled = false; }},
        {"outside", [](TransferFunction& t) { t.outside = OutsideObjects::Transparent; }},
        {"hRefMm", [](TransferFunction& t) { t.hRefMm = 2.0f; }},
    };
    const TransferFunction base = baseTf();
    std::size_t visited = 0;
    forEachRenderingField(base, [&visited](const auto&) { ++visited; });
    ASSERT_EQ(edits.size(), visited) << "a field on the list without an edit here";
    ASSERT_TRUE(sameForRendering(base, baseTf()));
    ASSERT_EQ(transferFunctionHash(base), transferFunctionHash(baseTf()));
    for (const auto& [field, edit] : edits) {
        TransferFunction t = base;
        edit(t);
        EXPECT_FALSE(sameForRendering(base, t)) << field;
        EXPECT_FALSE(sameForRendering(t, base)) << field;
        EXPECT_NE(transferFunctionHash(base), transferFunctionHash(t)) << field;
    }
}

TEST(TfRenderingFields, NamesChangeNeither) {
    const TransferFunction base = baseTf();
    TransferFunction t = base;
    t.name = "renamed";
    t.objects[0].name = "kidney";
    EXPECT_TRUE(sameForRendering(base, t));
    EXPECT_EQ(transferFunctionHash(base), transferFunctionHash(t));
}

}  // namespace
}  // namespace focal
