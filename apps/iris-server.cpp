// iris-server: relays frames from simulations to browsers and command-line clients, and their
// steering back (docs/PROTOCOL.md). Prints the ports it bound and the token, one "key value" a
// line, so that scripts and tests can read them; stops cleanly on SIGINT or SIGTERM.
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "core/error.h"
#include "net/secret.h"
#include "server/access.h"
#include "server/server.h"

namespace {

const char* kHelp = R"(usage: iris-server [options]
  --sim-port PORT     TCP port the simulations connect to (default 8100; 0 = any free port)
  --http-port PORT    HTTP port: web client, GET /api/simulations, WebSocket /ws (default 8080; 0 = any)
  --bind ADDR         address to listen on (default 127.0.0.1; 0.0.0.0 for every interface)
  --token T           steering token (default: a random one, printed at start)
  --sim-token T       the secret a simulation must present (iris-sim --insitu.token; default: a
                      random one, printed at start)
  --sim-token-file F  the same, read from F; F is made (mode 0600) with a random one if it does
                      not exist (iris-sim --insitu.tokenfile F)
  --viewers all|token all: anyone may watch, only the token steers (default); token: refuse
                      clients without the token
  --allowed-origin O  a page of origin O (http[s]://HOST[:PORT]) may open sessions, and HOST is
                      served, beside this server's own origin and loopback; repeatable; * = any
  --check-frames structure|decode
                      what is checked of every frame before it is forwarded: the JPEG/PNG file's
                      structure (default), or a whole decode as well (docs/SECURITY.md)
  --max-simulations N authenticated simulations at once (default 256)
  --max-clients N     HTTP connections, WebSocket sessions included (default 4096; an eighth of
                      them only for clients with the token)
  --clients-per-peer N  HTTP connections without the token from one address (default 64)
  --watch-lifetime S  seconds a session without the token lasts (default 3600; 0: no limit)
  --infoport PORT     answer the thesis's UDP ListVisualizations query on this port
  --web DIR           the browser client's files (default: web/ beside the build or install)
  --threads N         I/O threads (default 2)
  --quality Q         JPEG quality when the camera rests, 1..100 (default 85)
  --help              this text
Prints "sim-port P", "http-port P", ["infoport P",] "token T", "sim-token T", "limits ...",
"web DIR" and "url U", one a line. The connection limits are clamped to the descriptor limit.
)";

[[noreturn]] void usage_error(const std::string& line) {
    std::fprintf(stderr, "iris-server: %s (see --help)\n", line.c_str());
    std::exit(2);
}

long number(const std::string& flag, const char* text, long lo, long hi) {
    char* end = nullptr;
    errno = 0;
    long v = std::strtol(text, &end, 10);
    if (errno || end == text || *end || v < lo || v > hi)
        usage_error(flag + " " + text + ": expected an integer in " + std::to_string(lo) + "…" + std::to_string(hi));
    return v;
}

// web/ of the source tree or an install, found from the executable's own place.
std::string find_web_dir() {
    std::error_code ec;
    std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    std::vector<std::filesystem::path> candidates;
    if (!ec)
        for (const char* up : {"../web", "../../web", "../../../web", "../share/iris/web"})
            candidates.push_back(exe.parent_path() / up);
#ifdef IRIS_SOURCE_DIR
    candidates.push_back(std::filesystem::path(IRIS_SOURCE_DIR) / "web");
#endif
    for (const auto& c : candidates)
        if (std::filesystem::is_regular_file(c / "index.html", ec)) return std::filesystem::canonical(c, ec).string();
    return "";
}

}  // namespace

int main(int argc, char** argv) {
    setvbuf(stdout, nullptr, _IOLBF, 0);
    iris::server::Settings settings;
    settings.sim_port = 8100;
    settings.http_port = 8080;
    bool web_given = false;
    std::string sim_token_file;
    std::vector<std::string> args(argv + 1, argv + argc);
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& flag = args[i];
        if (flag == "--help" || flag == "-h") {
            std::fputs(kHelp, stdout);
            return 0;
        }
        static const std::vector<std::string> known = {"--sim-port", "--http-port", "--infoport", "--bind", "--token",
                                                       "--viewers", "--web", "--threads", "--quality", "--sim-token",
                                                       "--sim-token-file", "--allowed-origin", "--check-frames",
                                                       "--max-simulations", "--max-clients", "--clients-per-peer",
                                                       "--watch-lifetime"};
        if (std::find(known.begin(), known.end(), flag) == known.end()) usage_error("unknown option " + flag);
        if (i + 1 >= args.size()) usage_error(flag + " needs a value");
        const char* value = args[++i].c_str();
        if (flag == "--sim-port") settings.sim_port = uint16_t(number(flag, value, 0, 65535));
        else if (flag == "--http-port") settings.http_port = uint16_t(number(flag, value, 0, 65535));
        else if (flag == "--infoport") settings.info_port = int(number(flag, value, 0, 65535));
        else if (flag == "--bind") settings.bind = value;
        else if (flag == "--token" || flag == "--sim-token") {
            if (std::string why = iris::net::secret_problem(value); !why.empty()) usage_error(flag + ": " + why);
            (flag == "--token" ? settings.token : settings.sim_secret) = value;
        } else if (flag == "--sim-token-file") {
            sim_token_file = value;
        } else if (flag == "--viewers") {
            std::string v = value;
            if (v != "all" && v != "token") usage_error("--viewers " + v + ": expected all or token");
            settings.viewers = v == "token" ? iris::server::ViewerAccess::token : iris::server::ViewerAccess::all;
        } else if (flag == "--allowed-origin") {
            std::string v = value;
            iris::server::Origin origin;
            if (v != "*" && !iris::server::parse_origin(v, origin))
                usage_error("--allowed-origin " + v + ": expected http://HOST[:PORT], https://HOST[:PORT] or *");
            settings.allowed_origins.push_back(v);
        } else if (flag == "--check-frames") {
            std::string v = value;
            if (v != "structure" && v != "decode") usage_error("--check-frames " + v + ": expected structure or decode");
            settings.frame_check = v == "decode" ? iris::net::FrameCheck::decode : iris::net::FrameCheck::structure;
        } else if (flag == "--max-simulations") settings.max_simulations = int(number(flag, value, 1, 1 << 20));
        else if (flag == "--max-clients") settings.max_clients = int(number(flag, value, 2, 1 << 22));
        else if (flag == "--clients-per-peer") settings.clients_per_peer = int(number(flag, value, 1, 1 << 22));
        else if (flag == "--watch-lifetime") settings.watch_lifetime_s = int(number(flag, value, 0, 1 << 30));
        else if (flag == "--web") {
            settings.web_dir = value;
            web_given = true;
        } else if (flag == "--threads") settings.io_threads = int(number(flag, value, 1, 64));
        else if (flag == "--quality") settings.quality = int(number(flag, value, 1, 100));
        else usage_error("unknown option " + flag);
    }
    if (web_given && !std::filesystem::is_directory(settings.web_dir)) usage_error("--web " + settings.web_dir + ": not a folder");
    if (!web_given) settings.web_dir = find_web_dir();
    if (settings.token.empty()) settings.token = iris::server::make_token();
    if (!sim_token_file.empty()) {
        if (!settings.sim_secret.empty()) usage_error("--sim-token and --sim-token-file: give one of them");
        try {
            settings.sim_secret = iris::net::read_or_make_secret_file(sim_token_file);
        } catch (const iris::Error& e) {
            usage_error(std::string("--sim-token-file ") + e.what());
        }
    }
    if (settings.sim_secret.empty()) settings.sim_secret = iris::server::make_token();
    if (settings.sim_secret == settings.token) usage_error("--sim-token: must differ from the steering token");

    // Signals go to one waiting thread only: blocked here, before any thread starts, so every
    // thread inherits the mask.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    std::signal(SIGPIPE, SIG_IGN);

    try {
        iris::server::Server server(settings);
        const auto& s = server.settings();
        std::printf("sim-port %u\n", unsigned(server.sim_port()));
        std::printf("http-port %u\n", unsigned(server.http_port()));
        if (server.info_port() >= 0) std::printf("infoport %d\n", server.info_port());
        std::printf("token %s\n", s.token.c_str());
        std::printf("sim-token %s\n", s.sim_secret.c_str());
        std::printf("limits simulations %d http %d http-per-peer %d descriptors %ld\n", s.max_simulations, s.max_clients,
                    s.clients_per_peer, server.descriptors());
        if (!server.clamped().empty()) std::fprintf(stderr, "iris-server: %s\n", server.clamped().c_str());
        std::printf("web %s\n", s.web_dir.empty() ? "none (no web/index.html found; give --web DIR)" : s.web_dir.c_str());
        std::printf("url http://%s:%u/?token=%s\n", s.uri_host.c_str(), unsigned(server.http_port()), s.token.c_str());
        server.start();
        int received = 0;
        sigwait(&signals, &received);
        std::fprintf(stderr, "iris-server: %s, stopping\n", received == SIGINT ? "interrupted" : "terminated");
        server.stop();
    } catch (const iris::Error& e) {
        std::fprintf(stderr, "iris-server: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "iris-server: %s\n", e.what());
        return 1;
    }
    return 0;
}
