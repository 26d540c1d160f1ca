#include "net/secret.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>

#include "core/error.h"
#include "net/message.h"

namespace iris::net {

std::string make_secret() {
    std::random_device random;
    static const char* hex = "0123456789abcdef";
    std::string secret;
    for (int i = 0; i < 8; ++i) {
        uint32_t bits = random();
        for (int k = 0; k < 4; ++k) secret.push_back(hex[(bits >> (4 * k)) & 15]);
    }
    return secret;
}

std::string secret_problem(std::string_view secret) {
    if (secret.empty() || secret.size() > kMaxSecretBytes)
        return "must be 1 to " + std::to_string(kMaxSecretBytes) + " characters";
    for (char c : secret)
        if (c <= ' ' || c == '&' || c == '%' || c == '#' || c == '?' || c == '+' || uint8_t(c) >= 0x7f)
            return "must be printable ASCII without spaces, & % # ? +";
    return "";
}

bool same_secret(std::string_view given, std::string_view expected) {
    unsigned diff = given.size() == expected.size() ? 0u : 1u;
    for (size_t i = 0; i < expected.size(); ++i) {
        uint8_t g = i < given.size() ? uint8_t(given[i]) : uint8_t(0);
        diff |= unsigned(g ^ uint8_t(expected[i]));
    }
    return diff == 0 && !expected.empty();
}

std::string read_secret_file(const std::string& path) {
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw Error(path + ": cannot read the secret (" + std::strerror(errno) + ")");
    struct stat st {};
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd);
        throw Error(path + ": not a regular file");
    }
    if (st.st_mode & 077) {
        ::close(fd);
        char mode[8];
        std::snprintf(mode, sizeof mode, "%04o", unsigned(st.st_mode & 07777));
        throw Error(path + ": others may read this secret (mode " + mode + "); chmod 600 " + path);
    }
    std::string text(kMaxSecretBytes + 2, '\0');
    ssize_t n = ::read(fd, text.data(), text.size());
    ::close(fd);
    if (n < 0) throw Error(path + ": cannot read the secret (" + std::strerror(errno) + ")");
    text.resize(size_t(n));
    if (!text.empty() && text.back() == '\n') text.pop_back();
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (std::string why = secret_problem(text); !why.empty()) throw Error(path + ": the secret " + why);
    return text;
}

std::string read_or_make_secret_file(const std::string& path) {
    int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0) {
        if (errno == EEXIST) return read_secret_file(path);
        throw Error(path + ": cannot write the secret (" + std::strerror(errno) + ")");
    }
    std::string secret = make_secret();
    std::string line = secret + "\n";
    bool ok = ::write(fd, line.data(), line.size()) == ssize_t(line.size());
    ok = ::close(fd) == 0 && ok;
    if (!ok) throw Error(path + ": cannot write the secret");
    return secret;
}

}  // namespace iris::net
