#include "server/access.h"

#include <boost/asio/ip/address.hpp>

#include <algorithm>
#include <cctype>

#include "server/settings.h"

namespace iris::server {

namespace {

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = char(std::tolower(uint8_t(c)));
    return out;
}

bool valid_port(std::string_view digits, int& port) {
    if (digits.empty() || digits.size() > 5) return false;
    long v = 0;
    for (char c : digits) {
        if (c < '0' || c > '9') return false;
        v = v * 10 + (c - '0');
    }
    if (v < 1 || v > 65535) return false;
    port = int(v);
    return true;
}

bool is_ip(const std::string& host) {
    boost::system::error_code ec;
    boost::asio::ip::make_address(host, ec);
    return !ec;
}

bool is_loopback_host(const std::string& host) {
    if (host == "localhost" || (host.size() > 10 && host.ends_with(".localhost"))) return true;
    boost::system::error_code ec;
    auto a = boost::asio::ip::make_address(host, ec);
    if (ec) return false;
    if (a.is_v6() && a.to_v6().is_v4_mapped()) return boost::asio::ip::make_address_v4(boost::asio::ip::v4_mapped, a.to_v6()).is_loopback();
    return a.is_loopback();
}

}  // namespace

bool parse_host(std::string_view text, std::string& host, int& port) {
    port = 0;
    if (text.empty()) return false;
    if (text.front() == '[') {
        size_t close = text.find(']');
        if (close == std::string_view::npos) return false;
        host = lower(text.substr(1, close - 1));
        std::string_view rest = text.substr(close + 1);
        if (!rest.empty() && (rest.front() != ':' || !valid_port(rest.substr(1), port))) return false;
        return is_ip(host);
    }
    size_t colon = text.rfind(':');
    if (colon != std::string_view::npos) {
        if (!valid_port(text.substr(colon + 1), port)) return false;
        text = text.substr(0, colon);
    }
    if (text.empty()) return false;
    for (char c : text)
        if (!(std::isalnum(uint8_t(c)) || c == '.' || c == '-' || c == '_')) return false;
    host = lower(text);
    return true;
}

bool parse_origin(std::string_view text, Origin& out) {
    size_t sep = text.find("://");
    if (sep == std::string_view::npos) return false;
    out.scheme = lower(text.substr(0, sep));
    if (out.scheme != "http" && out.scheme != "https") return false;
    std::string_view rest = text.substr(sep + 3);
    if (!rest.empty() && rest.back() == '/') rest.remove_suffix(1);
    if (rest.find('/') != std::string_view::npos || rest.find('@') != std::string_view::npos) return false;
    if (!parse_host(rest, out.host, out.port)) return false;
    if (out.port == 0) out.port = out.scheme == "https" ? 443 : 80;
    return true;
}

bool host_allowed(std::string_view host_header, const Settings& settings) {
    if (host_header.empty()) return true;
    std::string host;
    int port = 0;
    if (!parse_host(host_header, host, port)) return false;
    if (is_ip(host) || is_loopback_host(host)) return true;
    std::string own = settings.uri_host;
    if (own.size() > 2 && own.front() == '[') own = own.substr(1, own.size() - 2);
    if (!own.empty() && host == lower(own)) return true;
    for (const std::string& allowed : settings.allowed_origins) {
        if (allowed == "*") return true;
        Origin o;
        if (parse_origin(allowed, o) && o.host == host) return true;
    }
    return false;
}

bool origin_allowed(std::string_view origin, std::string_view host_header, const Settings& settings) {
    if (origin.empty()) return true;  // not a browser
    for (const std::string& allowed : settings.allowed_origins)
        if (allowed == "*") return true;
    Origin o;
    if (!parse_origin(origin, o)) return false;  // "null" (a file, a sandboxed frame) among others
    if (is_loopback_host(o.host)) return true;
    std::string host;
    int port = 0;
    if (!host_header.empty() && parse_host(host_header, host, port)) {
        if (port == 0) port = o.scheme == "https" ? 443 : 80;
        if (host == o.host && port == o.port) return true;  // the page this server (or its proxy) served
    }
    for (const std::string& allowed : settings.allowed_origins) {
        Origin a;
        if (parse_origin(allowed, a) && a.scheme == o.scheme && a.host == o.host && a.port == o.port) return true;
    }
    return false;
}

std::string bearer_token(std::string_view authorization) {
    constexpr std::string_view prefix = "bearer ";
    if (authorization.size() <= prefix.size() || lower(authorization.substr(0, prefix.size())) != prefix) return "";
    std::string_view token = authorization.substr(prefix.size());
    while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
    while (!token.empty() && token.back() == ' ') token.remove_suffix(1);
    return std::string(token);
}

std::vector<std::pair<std::string, std::string>> security_headers(std::string_view host_header) {
    std::string connect = "'self'";
    std::string host;
    int port = 0;
    if (parse_host(host_header, host, port)) {
        // 'self' covers ws: of the page's own host in current browsers; named as well for older ones.
        std::string named(host_header);
        connect += " ws://" + named + " wss://" + named;
    }
    return {{"Content-Security-Policy", "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
                                        "connect-src " + connect + "; base-uri 'none'; form-action 'none'; frame-ancestors 'none'"},
            {"X-Frame-Options", "DENY"},
            {"Referrer-Policy", "no-referrer"},
            {"X-Content-Type-Options", "nosniff"},
            {"Cross-Origin-Opener-Policy", "same-origin"},
            {"Cross-Origin-Resource-Policy", "same-origin"}};
}

}  // namespace iris::server
