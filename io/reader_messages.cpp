// ReaderMessageCapture: GDCM's trace streams and ITK's output window sent to buffers for the
// length of one load, then restored; the text split into messages and merged with counts.
// METHOD: none (docs/IO.md, "Reader messages"). Messages keep GDCM's and ITK's wording.
#include "io/reader_messages.h"

#include <gdcmTrace.h>
#include <itkObject.h>
#include <itkOutputWindow.h>

#include <cctype>
#include <map>
#include <mutex>
#include <sstream>

namespace focal::io::detail {
namespace {

// GDCM's streams and ITK's output window are process-wide: two loads at once would mix their
// messages, and restoring would race, so loads take turns.
std::mutex g_loadMutex;

thread_local ReaderMessageCapture* t_active = nullptr;

// Collects each ITK message whole (ITK calls it once per message).
class CollectingOutputWindow : public itk::OutputWindow {
public:
    using Self = CollectingOutputWindow;
    using Pointer = itk::SmartPointer<Self>;
    itkFactorylessNewMacro(Self);
    itkTypeMacro(CollectingOutputWindow, itk::OutputWindow);

    void DisplayText(const char* text) override {
        if (text != nullptr) {
            messages.emplace_back(text);
        }
    }
    void DisplayErrorText(const char* text) override { DisplayText(text); }
    void DisplayWarningText(const char* text) override { DisplayText(text); }
    void DisplayGenericOutputText(const char* text) override { DisplayText(text); }
    void DisplayDebugText(const char* text) override { DisplayText(text); }

    std::vector<std::string> messages;

protected:
    CollectingOutputWindow() = default;
    ~CollectingOutputWindow() override = default;
};

bool startsWith(const std::string& s, std::size_t at, const char* prefix) {
    return s.compare(at, std::char_traits<char>::length(prefix), prefix) == 0;
}

// The header GDCM's and ITK's macros put before a message, and whether it marks an error.
bool headerAt(const std::string& s, std::size_t at, bool& isError) {
    for (const char* h : {"Warning: In ", "WARNING: In ", "Debug: In "}) {
        if (startsWith(s, at, h)) {
            isError = false;
            return true;
        }
    }
    for (const char* h : {"Error: In ", "ERROR: In "}) {
        if (startsWith(s, at, h)) {
            isError = true;
            return true;
        }
    }
    return false;
}

std::string collapseSpace(const std::string& s) {
    std::string out;
    bool space = false;
    for (const char c : s) {
        if (std::isspace(static_cast<unsigned char>(c)) != 0) {
            space = !out.empty();
            continue;
        }
        if (space) {
            out += ' ';
            space = false;
        }
        out += c;
    }
    return out;
}

// ITK's "ClassName (0x55d0c...): " names the object by its address, which differs per object:
// dropped, or every slice's identical message would count as a new one.
std::string dropObjectPrefix(const std::string& body) {
    const std::size_t open = body.find(" (0x");
    if (open == std::string::npos || body.find(' ') < open) {
        return body;
    }
    const std::size_t close = body.find("): ", open);
    if (close == std::string::npos) {
        return body;
    }
    for (std::size_t i = open + 4; i < close; ++i) {
        if (std::isxdigit(static_cast<unsigned char>(body[i])) == 0) {
            return body;
        }
    }
    return body.substr(close + 3);
}

void addMessage(std::vector<ReaderWarning>& out, std::map<std::string, std::size_t>& index,
                std::string text) {
    if (text.empty()) {
        return;
    }
    const auto [it, inserted] = index.emplace(text, out.size());
    if (inserted) {
        out.push_back(ReaderWarning{std::move(text), 0});
    }
    ++out[it->second].count;
}

void parseInto(const std::string& text, std::vector<ReaderWarning>& out,
               std::map<std::string, std::size_t>& index) {
    std::vector<std::size_t> starts;
    std::vector<bool> errors;
    std::size_t at = 0;
    while (at < text.size()) {
        bool isError = false;
        if (headerAt(text, at, isError)) {
            starts.push_back(at);
            errors.push_back(isError);
        }
        const std::size_t newline = text.find('\n', at);
        if (newline == std::string::npos) {
            break;
        }
        at = newline + 1;
    }
    if (starts.empty()) {
        addMessage(out, index, dropObjectPrefix(collapseSpace(text)));
        return;
    }
    addMessage(out, index, collapseSpace(text.substr(0, starts.front())));
    for (std::size_t m = 0; m < starts.size(); ++m) {
        const std::size_t end = m + 1 < starts.size() ? starts[m + 1] : text.size();
        const std::size_t lineEnd = text.find('\n', starts[m]);
        const std::size_t bodyStart =
            lineEnd == std::string::npos || lineEnd > end ? end : lineEnd + 1;
        std::string body = dropObjectPrefix(collapseSpace(text.substr(bodyStart, end - bodyStart)));
        if (body.empty()) {
            // A header with nothing after it: its location is all there is to report.
            body = collapseSpace(text.substr(starts[m], end - starts[m]));
        }
        addMessage(out, index, errors[m] && !body.empty() ? "error: " + body : body);
    }
}

}  // namespace

struct ReaderMessageCapture::State {
    std::unique_lock<std::mutex> lock{g_loadMutex};
    std::ostringstream gdcmText;
    std::ostream* previousDebug = &gdcm::Trace::GetDebugStream();
    std::ostream* previousWarning = &gdcm::Trace::GetWarningStream();
    std::ostream* previousError = &gdcm::Trace::GetErrorStream();
    bool previousWarningFlag = gdcm::Trace::GetWarningFlag();
    bool previousErrorFlag = gdcm::Trace::GetErrorFlag();
    itk::OutputWindow::Pointer previousWindow = itk::OutputWindow::GetInstance();
    bool previousItkWarnings = itk::Object::GetGlobalWarningDisplay();
    CollectingOutputWindow::Pointer window = CollectingOutputWindow::New();
    ReaderMessageCapture* previousActive = t_active;
};

ReaderMessageCapture::ReaderMessageCapture() : m_state(std::make_unique<State>()) {
    gdcm::Trace::SetDebugStream(m_state->gdcmText);
    gdcm::Trace::SetWarningStream(m_state->gdcmText);
    gdcm::Trace::SetErrorStream(m_state->gdcmText);
    gdcm::Trace::SetWarning(true);
    gdcm::Trace::SetError(true);
    itk::OutputWindow::SetInstance(m_state->window);
    itk::Object::SetGlobalWarningDisplay(true);
    t_active = this;
}

ReaderMessageCapture::~ReaderMessageCapture() {
    t_active = m_state->previousActive;
    itk::Object::SetGlobalWarningDisplay(m_state->previousItkWarnings);
    itk::OutputWindow::SetInstance(m_state->previousWindow);
    gdcm::Trace::SetWarning(m_state->previousWarningFlag);
    gdcm::Trace::SetError(m_state->previousErrorFlag);
    gdcm::Trace::SetDebugStream(*m_state->previousDebug);
    gdcm::Trace::SetWarningStream(*m_state->previousWarning);
    gdcm::Trace::SetErrorStream(*m_state->previousError);
}

std::vector<ReaderWarning> ReaderMessageCapture::take() {
    std::vector<ReaderWarning> out;
    std::map<std::string, std::size_t> index;
    parseInto(m_state->gdcmText.str(), out, index);
    for (const std::string& m : m_state->window->messages) {
        parseInto(m, out, index);
    }
    m_state->gdcmText.str({});
    m_state->window->messages.clear();
    return out;
}

void attachReaderWarnings(VolumeInfo& info) {
    if (t_active == nullptr) {
        return;
    }
    for (ReaderWarning& w : t_active->take()) {
        info.readerWarnings.push_back(std::move(w));
    }
}

std::vector<ReaderWarning> parseReaderText(const std::string& text) {
    std::vector<ReaderWarning> out;
    std::map<std::string, std::size_t> index;
    parseInto(text, out, index);
    return out;
}

}  // namespace focal::io::detail
