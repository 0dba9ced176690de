// Autosave files (see the header): POSIX open/fsync/rename/flock. METHOD: none.
// Choices: the lock is a separate file because rename replaces the autosave's inode; a failed
// write removes its temporary file and leaves the old autosave as it was.
#include "app/core/autosave.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <system_error>

#include "app/core/session.h"
#include "io/io_error.h"

namespace focal::app {

namespace fs = std::filesystem;

namespace {

std::string errnoText(const fs::path& path, const char* what) {
    return path.string() + ": " + what + ": " + std::strerror(errno);
}

bool writeAll(int fd, const std::string& text) {
    const char* p = text.data();
    std::size_t left = text.size();
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            return false;
        }
        p += n;
        left -= static_cast<std::size_t>(n);
    }
    return true;
}

std::string utcStamp() {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
    return buf;
}

fs::path lockFileOf(const fs::path& json) {
    fs::path lock = json;
    lock.replace_extension(".lock");
    return lock;
}

fs::path tempFileOf(const fs::path& file) {
    fs::path tmp = file;
    tmp += ".tmp";
    return tmp;
}

bool isAutosaveName(const fs::path& p) {
    const std::string name = p.filename().string();
    return name.rfind("session-", 0) == 0 && p.extension() == ".json";
}

}  // namespace

fs::path autosaveDir() {
    const char* own = std::getenv("FOCAL_STATE_DIR");
    if (own != nullptr && own[0] != '\0') {
        return fs::path(own);
    }
    const char* xdg = std::getenv("XDG_STATE_HOME");
    if (xdg != nullptr && xdg[0] != '\0') {
        return fs::path(xdg) / "focal";
    }
    const char* home = std::getenv("HOME");
    if (home != nullptr && home[0] != '\0') {
        return fs::path(home) / ".local" / "state" / "focal";
    }
    return {};
}

std::string writeFileAtomically(const fs::path& path, const std::string& text) {
    const fs::path tmp = tempFileOf(path);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd < 0) {
        return errnoText(tmp, "cannot create the temporary file");
    }
    std::string error;
    if (!writeAll(fd, text)) {
        error = errnoText(tmp, "write failed");
    } else if (::fsync(fd) != 0) {
        error = errnoText(tmp, "fsync failed");
    }
    if (::close(fd) != 0 && error.empty()) {
        error = errnoText(tmp, "close failed");
    }
    if (error.empty() && ::rename(tmp.c_str(), path.c_str()) != 0) {
        error = errnoText(path, "cannot replace the file");
    }
    if (!error.empty()) {
        ::unlink(tmp.c_str());
        return error;
    }
    // The rename itself is durable once the folder's entry is on disk.
    const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
    const int dirFd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dirFd >= 0) {
        ::fsync(dirFd);
        ::close(dirFd);
    }
    return "";
}

std::optional<FileLock> FileLock::tryLock(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    if (fd < 0) {
        return std::nullopt;
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        ::close(fd);
        return std::nullopt;
    }
    return FileLock(fd, path);
}

FileLock::FileLock(FileLock&& other) noexcept : m_fd(other.m_fd), m_path(std::move(other.m_path)) {
    other.m_fd = -1;
}

FileLock& FileLock::operator=(FileLock&& other) noexcept {
    if (this != &other) {
        if (m_fd >= 0) {
            ::close(m_fd);
        }
        m_fd = other.m_fd;
        m_path = std::move(other.m_path);
        other.m_fd = -1;
    }
    return *this;
}

FileLock::~FileLock() {
    if (m_fd >= 0) {
        ::close(m_fd);  // closing the last descriptor releases the flock
    }
}

std::unique_ptr<AutosaveSlot> AutosaveSlot::open(const fs::path& dir, long pid,
                                                 std::string& error) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
        error = dir.string() + ": cannot create the autosave folder: " + ec.message();
        return nullptr;
    }
    for (int n = 0; n < 100; ++n) {
        std::string id = std::to_string(pid);
        if (n > 0) {
            id += '-';
            id += std::to_string(n);
        }
        const fs::path file = dir / ("session-" + id + ".json");
        std::optional<FileLock> lock = FileLock::tryLock(lockFileOf(file));
        if (!lock) {
            continue;  // a live workbench (or a recovery claim) holds this name
        }
        if (fs::exists(file, ec)) {
            continue;  // a dead process of the same PID left it: it waits for recovery
        }
        return std::unique_ptr<AutosaveSlot>(new AutosaveSlot(std::move(*lock), file));
    }
    error = dir.string() + ": no free autosave name for process " + std::to_string(pid);
    return nullptr;
}

std::string AutosaveSlot::save(const io::AutosaveRecord& record) {
    return writeFileAtomically(m_file, io::autosaveToJson(record));
}

void AutosaveSlot::discard() {
    std::error_code ec;
    fs::remove(m_file, ec);
    fs::remove(tempFileOf(m_file), ec);
    fs::remove(m_lock.path(), ec);  // still locked by us: nobody can mistake it for a dead owner
}

fs::path setAside(const fs::path& file) {
    const std::string stamp = utcStamp();
    std::error_code ec;
    for (int n = 0; n < 100; ++n) {
        std::string suffix = ".corrupt-" + stamp;
        if (n > 0) {
            suffix += '-';
            suffix += std::to_string(n);
        }
        fs::path target = file;
        target += suffix;
        if (fs::exists(target, ec)) {
            continue;
        }
        fs::rename(file, target, ec);
        return ec ? fs::path() : target;
    }
    return {};
}

RecoveryScan scanAutosaves(const fs::path& dir) {
    RecoveryScan scan;
    std::error_code ec;
    std::vector<fs::path> files;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        if (isAutosaveName(it->path()) && it->is_regular_file(ec)) {
            files.push_back(it->path());
        }
    }
    for (const fs::path& file : files) {
        std::optional<FileLock> lock = FileLock::tryLock(lockFileOf(file));
        if (!lock) {
            continue;  // its workbench is running
        }
        fs::remove(tempFileOf(file), ec);  // a save the crash interrupted; the file is whole
        std::ifstream in(file, std::ios::binary);
        std::ostringstream text;
        text << in.rdbuf();
        try {
            if (!in) {
                throw io::IoError(file.string(), "cannot read");
            }
            RecoveryCandidate c;
            c.record = io::parseAutosave(text.str(), file.string());
            c.file = file;
            c.savedAt = fs::last_write_time(file, ec);
            c.claim = std::make_shared<FileLock>(std::move(*lock));
            scan.found.push_back(std::move(c));
        } catch (const std::exception& e) {
            const fs::path aside = setAside(file);
            scan.reports.push_back(std::string(e.what()) + " (autosave " +
                                   (aside.empty() ? "could not be set aside"
                                                  : "set aside as " + aside.filename().string()) +
                                   ")");
            fs::remove(lock->path(), ec);
        }
    }
    std::sort(scan.found.begin(), scan.found.end(),
              [](const RecoveryCandidate& a, const RecoveryCandidate& b) {
                  return a.savedAt > b.savedAt;
              });
    return scan;
}

void dismissRecovery(RecoveryCandidate& candidate) {
    std::error_code ec;
    fs::remove(candidate.file, ec);
    if (candidate.claim) {
        fs::remove(candidate.claim->path(), ec);
        candidate.claim.reset();
    }
}

io::AutosaveRecord autosaveRecord(const AppState& state, int widthPx, int heightPx,
                                  const vec3& background, long pid) {
    io::AutosaveRecord r;
    r.session = sessionPreset(state, widthPx, heightPx, background);
    // Only this local file names the label file: sidecars record its hash alone.
    if (r.session.session && r.session.session->labels &&
        r.session.session->labels->source == io::SessionLabels::Source::File) {
        std::error_code ec;
        r.session.session->labels->path = fs::absolute(state.data.labels.path, ec).string();
    }
    r.volumePath = state.data.path;
    const OrbitPose& pose = state.orbit.pose();
    r.view.orbitTargetMm = pose.targetMm;
    r.view.orbitDistanceMm = pose.distanceMm;
    r.view.orbitYawRad = pose.yawRad;
    r.view.orbitPitchRad = pose.pitchRad;
    r.view.orthographic = pose.orthographic;
    r.view.fovYRad = pose.fovYRad;
    r.view.windowWidthHu = state.edit.window.width;
    r.view.windowLevelHu = state.edit.window.level;
    r.view.cursorWorldMm = state.edit.cursorWorldMm;
    r.pid = pid;
    return r;
}

std::vector<std::string> applyAutosave(AppState& state, const io::AutosaveRecord& record,
                                       const fs::path& file) {
    const double aspect = double(std::max(1, record.session.image.width)) /
                          double(std::max(1, record.session.image.height));
    std::vector<std::string> warnings = applyPreset(state, record.session, aspect);
    OrbitPose& pose = state.orbit.pose();
    pose.targetMm = record.view.orbitTargetMm;
    pose.distanceMm = record.view.orbitDistanceMm;
    pose.yawRad = record.view.orbitYawRad;
    pose.pitchRad = record.view.orbitPitchRad;
    pose.orthographic = record.view.orthographic;
    pose.fovYRad = record.view.fovYRad;
    state.edit.window = {record.view.windowWidthHu, record.view.windowLevelHu};
    if (state.hasVolume()) {
        setCursor(state, record.view.cursorWorldMm);
    }
    const std::string labelError = applySessionLabels(state, record.session, file);
    if (!labelError.empty()) {
        warnings.push_back(labelError);
    }
    return warnings;
}

}  // namespace focal::app
