// IoError: the one exception type for user-file problems. It names the file, what was expected
// and what was found, so that every message a user sees says which file and why.
// METHOD: none (infrastructure); see docs/ERRORS.md for the message conventions.
#pragma once

#include <stdexcept>
#include <string>

namespace focal::io {

class IoError : public std::runtime_error {
public:
    IoError(std::string path, std::string problem)
        : std::runtime_error(path + ": " + problem),
          m_path(std::move(path)),
          m_problem(std::move(problem)) {}
    const std::string& path() const { return m_path; }
    const std::string& problem() const { return m_problem; }

private:
    std::string m_path;
    std::string m_problem;
};

}  // namespace focal::io
