// Errors carry one line that names what failed and why; tools print it and exit non-zero.
#pragma once

#include <stdexcept>
#include <string>

namespace iris {

struct Error : std::runtime_error {
    explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace iris
