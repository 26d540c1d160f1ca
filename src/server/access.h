// Which requests the HTTP port answers (pure: the sessions and the tests call the same code):
// the Host a request names (DNS rebinding), the Origin of a page opening a WebSocket session, the
// token a request shows, and the security headers of every answer.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace iris::server {

struct Settings;

// scheme://host[:port] as a browser sends it in Origin, split; false when it is not one (e.g. "null").
struct Origin {
    std::string scheme, host;  // lowercase; an IPv6 host without its brackets
    int port = 0;              // the scheme's default when none is given
};
bool parse_origin(std::string_view text, Origin& out);

// host[:port] of a Host header, split (lowercase, IPv6 without brackets); false when malformed.
bool parse_host(std::string_view text, std::string& host, int& port);

// Whether a Host header is one this server answers to: a request a browser sends to a name that an
// attacker's DNS points at this machine (DNS rebinding) names that name, so only IP literals,
// localhost (and *.localhost), this machine's own name (the one in the lists) and the hosts of
// --allowed-origin are taken. An empty Host (a client without one) is taken.
bool host_allowed(std::string_view host_header, const Settings& settings);

// Whether a page of `origin` may open a WebSocket session (browsers always send Origin with one;
// other clients send none, which is taken): the origin the server serves (the request's own Host),
// any loopback origin (127.0.0.0/8, ::1, localhost), an --allowed-origin, or anything with "*".
bool origin_allowed(std::string_view origin, std::string_view host_header, const Settings& settings);

// The token of "Authorization: Bearer T" ("" when there is none).
std::string bearer_token(std::string_view authorization);

// name: value pairs every HTTP answer carries: Content-Security-Policy (scripts, styles, images and
// connections from this origin only; no framing, no plugins, no base or form targets elsewhere),
// X-Frame-Options DENY, Referrer-Policy no-referrer (the page's URL holds the token),
// X-Content-Type-Options nosniff, Cross-Origin-Opener-Policy and -Resource-Policy same-origin.
std::vector<std::pair<std::string, std::string>> security_headers(std::string_view host_header);

}  // namespace iris::server
