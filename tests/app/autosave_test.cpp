// Autosave (docs/RELIABILITY.md): a writer killed at random points never leaves a torn file; a
// failed save keeps the previous one; corrupt or foreign files are set aside and reported; live
// owners' files are not offered, dead owners' are, once; restoring renders the same bits.
#include "app/core/autosave.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <random>
#include <set>
#include <thread>

#include "app/core/session.h"
#include "io/io_error.h"
#include "io/volume_loader.h"
#include "tests/app/full_frame.h"
#include "tests/test_util.h"

namespace focal::app {
namespace {

namespace fs = std::filesystem;

std::string readAll(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeText(const fs::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
}

AppState phantomState() {
    AppState state;
    LoadedVolume loaded;
    loaded.volume = io::loadVolume("phantom:48x40x16");
    loaded.name = "phantom";
    loaded.path = "phantom:48x40x16";
    installVolume(state, std::move(loaded));
    return state;
}

// A record whose text differs from the others in content and in length (a torn write of a
// longer one cannot look like a shorter one).
io::AutosaveRecord recordNumber(int k) {
    io::AutosaveRecord r;
    r.session.name = "save " + std::to_string(k);
    r.session.description = std::string(std::size_t(40000) * std::size_t(1 + k), char('a' + k));
    r.volumePath = "phantom";
    r.pid = 1000 + k;
    return r;
}

TEST(Autosave, KilledWriterLeavesThePreviousOrTheNewFileNeverATornOne) {
    test::TempDir dir;
    const fs::path file = dir / "session-1.json";
    constexpr int kVariants = 12;
    std::vector<std::string> texts;
    for (int k = 0; k < kVariants; ++k) {
        texts.push_back(io::autosaveToJson(recordNumber(k)));
    }
    const std::set<std::string> whole(texts.begin(), texts.end());
    ASSERT_EQ(writeFileAtomically(file, texts[0]), "");
    std::mt19937 rng(20261223u);
    std::uniform_int_distribution<int> delayUs(0, 25000);
    int killedMidSave = 0;
    for (int trial = 0; trial < 100; ++trial) {
        const pid_t child = fork();
        ASSERT_GE(child, 0);
        if (child == 0) {
            for (std::size_t k = std::size_t(trial) % kVariants;; k = (k + 1) % kVariants) {
                if (!writeFileAtomically(file, texts[k]).empty()) {
                    _exit(3);
                }
            }
        }
        std::this_thread::sleep_for(std::chrono::microseconds(delayUs(rng)));
        ASSERT_EQ(kill(child, SIGKILL), 0);
        int status = 0;
        ASSERT_EQ(waitpid(child, &status, 0), child);
        ASSERT_TRUE(WIFSIGNALED(status)) << "the writer exited by itself: a save failed";
        fs::path tmp = file;
        tmp += ".tmp";
        killedMidSave += fs::exists(tmp) ? 1 : 0;
        const std::string now = readAll(file);
        ASSERT_EQ(whole.count(now), 1u)
            << "trial " << trial << ": a torn file of " << now.size() << " bytes";
        EXPECT_NO_THROW(io::parseAutosave(now, file.string()));
    }
    // The kills must land inside saves for the property to mean anything.
    EXPECT_GT(killedMidSave, 0);
    RecordProperty("killed_mid_save", killedMidSave);
}

TEST(Autosave, FailedSaveKeepsThePreviousFile) {
    test::TempDir dir;
    const fs::path file = dir / "session-1.json";
    const std::string before = io::autosaveToJson(recordNumber(1));
    ASSERT_EQ(writeFileAtomically(file, before), "");
    fs::path tmp = file;
    tmp += ".tmp";
    fs::create_directory(tmp);  // the temporary file cannot be created: the save fails
    const std::string error = writeFileAtomically(file, io::autosaveToJson(recordNumber(2)));
    EXPECT_NE(error.find("session-1.json.tmp"), std::string::npos) << error;
    EXPECT_TRUE(readAll(file) == before) << "the previous autosave changed";
}

TEST(Autosave, CorruptAutosaveIsSetAsideAndReported) {
    test::TempDir dir;
    writeText(dir / "session-424242.json", "{\"focal_autosave\": 1, \"pid\": ");
    writeText(dir / "session-424243.json", "{\"version\": 1, \"name\": \"a preset\"}");
    const RecoveryScan scan = scanAutosaves(dir.path());
    EXPECT_TRUE(scan.found.empty());
    ASSERT_EQ(scan.reports.size(), 2u);
    std::string all = scan.reports[0] + "\n" + scan.reports[1];
    EXPECT_NE(all.find("session-424242.json: malformed JSON"), std::string::npos) << all;
    EXPECT_NE(all.find("session-424243.json: not a focal autosave file"), std::string::npos) << all;
    EXPECT_NE(all.find("set aside as session-424242.json.corrupt-"), std::string::npos) << all;
    EXPECT_FALSE(fs::exists(dir / "session-424242.json"));
    EXPECT_FALSE(fs::exists(dir / "session-424243.json"));
    int asideCount = 0;
    for (const auto& e : fs::directory_iterator(dir.path())) {
        asideCount += e.path().filename().string().find(".corrupt-") != std::string::npos ? 1 : 0;
    }
    EXPECT_EQ(asideCount, 2);
    EXPECT_TRUE(scanAutosaves(dir.path()).reports.empty());  // reported once, not every start
}

TEST(Autosave, ALiveOwnersFileIsNotOfferedADeadOnesIsOfferedOnce) {
    test::TempDir dir;
    std::string error;
    std::unique_ptr<AutosaveSlot> slot = AutosaveSlot::open(dir.path(), 777, error);
    ASSERT_TRUE(slot) << error;
    EXPECT_EQ(slot->file().filename(), "session-777.json");
    ASSERT_EQ(slot->save(recordNumber(3)), "");
    EXPECT_TRUE(scanAutosaves(dir.path()).found.empty());  // its owner holds the lock
    // A second workbench with the same PID (a reused one) takes another name.
    std::unique_ptr<AutosaveSlot> twin = AutosaveSlot::open(dir.path(), 777, error);
    ASSERT_TRUE(twin) << error;
    EXPECT_EQ(twin->file().filename(), "session-777-1.json");
    twin->discard();
    slot.reset();  // the owner dies without a clean exit: the lock goes, the file stays
    RecoveryScan first = scanAutosaves(dir.path());
    ASSERT_EQ(first.found.size(), 1u);
    EXPECT_EQ(first.found[0].record.session.name, "save 3");
    // While the first scanner holds its claim, a second one (another workbench) is not offered it.
    EXPECT_TRUE(scanAutosaves(dir.path()).found.empty());
    dismissRecovery(first.found[0]);
    EXPECT_TRUE(scanAutosaves(dir.path()).found.empty());
    EXPECT_FALSE(fs::exists(dir / "session-777.json"));
}

TEST(Autosave, ACleanExitLeavesNothingToRecover) {
    test::TempDir dir;
    std::string error;
    std::unique_ptr<AutosaveSlot> slot = AutosaveSlot::open(dir.path(), 778, error);
    ASSERT_TRUE(slot) << error;
    ASSERT_EQ(slot->save(recordNumber(4)), "");
    slot->discard();
    slot.reset();
    EXPECT_TRUE(scanAutosaves(dir.path()).found.empty());
    EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(Autosave, SavesAreDueTwoSecondsAfterTheLastChange) {
    AutosaveDebounce d;
    EXPECT_FALSE(d.due(100.0));
    d.changed(10.0);
    EXPECT_FALSE(d.due(11.9));
    d.changed(11.0);  // another change restarts the delay
    EXPECT_FALSE(d.due(12.9));
    EXPECT_TRUE(d.due(13.0));
    d.saved();
    EXPECT_FALSE(d.due(20.0));
}

TEST(Autosave, TheFolderIsFocalStateDirThenXdgStateHomeThenHome) {
    const auto keep = [](const char* name) {
        const char* v = std::getenv(name);
        return v ? std::optional<std::string>(v) : std::nullopt;
    };
    const auto own = keep("FOCAL_STATE_DIR"), xdg = keep("XDG_STATE_HOME"), home = keep("HOME");
    setenv("FOCAL_STATE_DIR", "/tmp/focal-own", 1);
    setenv("XDG_STATE_HOME", "/tmp/xdg-state", 1);
    setenv("HOME", "/tmp/home", 1);
    EXPECT_EQ(autosaveDir(), fs::path("/tmp/focal-own"));
    unsetenv("FOCAL_STATE_DIR");
    EXPECT_EQ(autosaveDir(), fs::path("/tmp/xdg-state/focal"));
    setenv("XDG_STATE_HOME", "", 1);  // empty counts as unset (XDG)
    EXPECT_EQ(autosaveDir(), fs::path("/tmp/home/.local/state/focal"));
    const auto restore = [](const char* name, const std::optional<std::string>& v) {
        v ? setenv(name, v->c_str(), 1) : unsetenv(name);
    };
    restore("FOCAL_STATE_DIR", own);
    restore("XDG_STATE_HOME", xdg);
    restore("HOME", home);
}

// The first full-quality frame of the state's 3D view, as the workbench requests it.
RenderedFrame renderView(const AppState& state, int w, int h) {
    RenderService service;
    RenderRequest r;
    r.volume = state.data.volume;
    r.labels = state.data.labels.volume;
    r.scene = state.edit.scene;
    r.camera = state.orbit.pose().toCamera();
    r.width = w;
    r.height = h;
    return test::waitForFullFrame(service, std::move(r));
}

TEST(Autosave, RestoreRendersTheSamePictureBitForBit) {
    AppState state = phantomState();
    RenderScene& scene = state.edit.scene;
    scene.settings.context.mode = ContextMode::Boundary;
    scene.settings.context.shading = true;
    scene.features.sigmaMm = 0.7;
    scene.contextTf = tfPresetContrastVessels();
    scene.focalTf = tfPresetBone();
    Pose pose = scene.focal.pose();
    pose.centreMm += dvec3(2.3, -1.1, 0.7);
    pose.sizeMm = dvec3(19.3, 12.1, 8.9);
    pose.rotation = rotationFromEulerDeg(dvec3(11.0, -23.0, 47.0));
    scene.focal = FocalShape(pose, Ellipsoid{});
    state.orbit.orbit(41.0, -17.0);
    state.orbit.zoom(1.7);
    state.edit.window = {350.0, 45.0};
    const int w = 61;
    const int h = 47;
    const RenderedFrame before = renderView(state, w, h);

    test::TempDir dir;
    std::string error;
    std::unique_ptr<AutosaveSlot> slot = AutosaveSlot::open(dir.path(), 779, error);
    ASSERT_TRUE(slot) << error;
    ASSERT_EQ(slot->save(autosaveRecord(state, w, h, vec3(0.0f), 779)), "");
    slot.reset();  // killed
    RecoveryScan scan = scanAutosaves(dir.path());
    ASSERT_EQ(scan.found.size(), 1u);
    const io::AutosaveRecord& record = scan.found[0].record;
    EXPECT_EQ(record.volumePath, "phantom:48x40x16");

    AppState restored;  // a fresh start: the record's volume reopened from its path
    LoadedVolume loaded;
    loaded.volume = io::loadVolume(record.volumePath);
    loaded.path = record.volumePath;
    installVolume(restored, std::move(loaded));
    const std::vector<std::string> warnings = applyAutosave(restored, record, scan.found[0].file);
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    EXPECT_EQ(restored.orbit.pose(), state.orbit.pose());
    EXPECT_EQ(restored.edit.window, state.edit.window);
    const RenderedFrame after = renderView(restored, w, h);
    ASSERT_EQ(after.rgba.size(), before.rgba.size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < after.rgba.size(); ++i) {
        differing += after.rgba[i] != before.rgba[i] ? 1 : 0;
    }
    EXPECT_EQ(differing, 0u) << "of " << after.rgba.size() << " bytes";
    std::size_t lit = 0;  // an empty picture would match trivially
    for (std::size_t i = 0; i + 3 < before.rgba.size(); i += 4) {
        lit += before.rgba[i] > 40 || before.rgba[i + 1] > 40 ? 1 : 0;
    }
    EXPECT_GT(lit, std::size_t(w * h / 20));
}

}  // namespace
}  // namespace focal::app
