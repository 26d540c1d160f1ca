// iris-client: the command-line client of iris-server (README.md, "iris-server and iris-client"):
// list the simulations, send any steering message, save frames as PNG, record an MP4 through
// ffmpeg, measure the latency from a camera command to the first frame rendered with it, and the
// frames per second delivered while the camera orbits.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "net/image_codec.h"
#include "net/message.h"
#include "server/client.h"

using json = nlohmann::json;
using namespace std::chrono_literals;
using iris::Error;

namespace {

const char* kHelp = R"(usage: iris-client --server http://HOST:PORT [--token T] COMMAND
commands:
  list                                  one line per simulation: name, image size, step, state, viewers
  --sim NAME send MESSAGE [VALUES...]   any steering message by name (docs/PROTOCOL.md), e.g.
                                          send CameraPosition 0 0 3      send Weighting 0.5
                                          send DataSourceA E_magnitude   send SimPause
                                          send SceneUpdate scene.json    send Clipping 0 0 0 1 0.5 1
                                          send TransferFunctionA 0 0 0 0  1 1 1 1   (r g b a per entry)
                                          send Quality 70 [adaptive|fixed]   send RequestImage png
                                        a single JSON value ([...], {...}) is sent as it is
  --sim NAME save --frames N --out DIR  N frames as DIR/frame_00000.png ...
  --sim NAME record --seconds S --out FILE.mp4 [--fps F]   an H.264 video through ffmpeg
  --sim NAME latency --count N          median and 95th percentile ms from a camera command to the
                                        first frame rendered with it
  --sim NAME fps --seconds S [--rate HZ] [--fixed [--quality Q]] [--json]
                                        orbit the camera continuously (CameraPosition at HZ, default
                                        120) and count the frames received and decoded per second
                                        (median over 1-s windows); --fixed asks for full-size frames
                                        at quality Q (default 85) instead of previews while the camera
                                        moves, and for adaptive quality again afterwards;
                                        pause the simulation first (send SimPause) to count only
                                        the frames the camera asks for
  --help                                this text
Steering needs the server's token (printed by iris-server at start).
)";

[[noreturn]] void usage_error(const std::string& line) {
    std::fprintf(stderr, "iris-client: %s (see --help)\n", line.c_str());
    std::exit(2);
}

struct Options {
    std::string server, token, sim, command, out;
    std::vector<std::string> values;
    long frames = 0, count = 0;
    double seconds = 0;
    int fps = 25;
    double rate = 120;
    bool json = false, fixed = false;
    int quality = 85;
};

double parse_number(const std::string& text, const std::string& what) {
    char* end = nullptr;
    double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end || !std::isfinite(v)) throw Error(what + ": '" + text + "' is not a finite number");
    return v;
}

long parse_count(const std::string& flag, const std::string& text, long lo, long hi) {
    char* end = nullptr;
    long v = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end || v < lo || v > hi) usage_error(flag + " " + text + ": expected an integer in " + std::to_string(lo) + "…" + std::to_string(hi));
    return v;
}

Options parse(int argc, char** argv) {
    Options o;
    std::vector<std::string> args(argv + 1, argv + argc);
    if (std::find(args.begin(), args.end(), "--help") != args.end() || std::find(args.begin(), args.end(), "-h") != args.end()) {
        std::fputs(kHelp, stdout);
        std::exit(0);
    }
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= args.size()) usage_error(a + " needs a value");
            return args[++i];
        };
        if (!o.command.empty() && o.command == "send" && a.rfind("--", 0) != 0) {
            o.values.push_back(a);
        } else if (a == "--server") o.server = value();
        else if (a == "--token") o.token = value();
        else if (a == "--sim") o.sim = value();
        else if (a == "--frames") o.frames = parse_count(a, value(), 1, 1000000);
        else if (a == "--count") o.count = parse_count(a, value(), 1, 100000);
        else if (a == "--seconds") {
            std::string v = value();
            try {
                o.seconds = parse_number(v, "--seconds");
            } catch (const Error& e) {
                usage_error(e.what());
            }
            if (o.seconds <= 0 || o.seconds > 86400) usage_error("--seconds " + v + ": expected 0 < S <= 86400");
        } else if (a == "--fps") o.fps = int(parse_count(a, value(), 1, 120));
        else if (a == "--rate") o.rate = double(parse_count(a, value(), 1, 1000));
        else if (a == "--quality") o.quality = int(parse_count(a, value(), 1, 100));
        else if (a == "--json") o.json = true;
        else if (a == "--fixed") o.fixed = true;
        else if (a == "--out") o.out = value();
        else if (a.rfind("--", 0) == 0) usage_error("unknown option " + a);
        else if (o.command.empty()) o.command = a;
        else usage_error("unexpected argument " + a);
    }
    if (o.server.empty()) usage_error("--server http://HOST:PORT is required");
    if (o.command.empty()) usage_error("a command is required: list, send, save, record, latency or fps");
    static const std::vector<std::string> commands = {"list", "send", "save", "record", "latency", "fps"};
    if (std::find(commands.begin(), commands.end(), o.command) == commands.end()) usage_error("unknown command " + o.command);
    if (o.command != "list" && o.sim.empty()) usage_error(o.command + " needs --sim NAME");
    if (o.command == "send" && o.values.empty()) usage_error("send needs a MESSAGE name");
    if (o.command == "save" && (o.frames < 1 || o.out.empty())) usage_error("save needs --frames N and --out DIR");
    if (o.command == "record" && (o.seconds <= 0 || o.out.empty())) usage_error("record needs --seconds S and --out FILE.mp4");
    if (o.command == "latency" && o.count < 1) usage_error("latency needs --count N");
    if (o.command == "fps" && o.seconds < 1) usage_error("fps needs --seconds S (at least 1: the rate is counted over 1-s windows)");
    return o;
}

int list(const std::string& host, uint16_t port, const std::string& token) {
    int status = 0;
    std::string body = iris::server::http_get(host, port, "/api/simulations", &status, token);
    if (status != 200) throw Error("GET /api/simulations: HTTP " + std::to_string(status));
    json all = json::parse(body, nullptr, false);
    if (!all.is_array()) throw Error("GET /api/simulations: not a JSON list");
    for (const json& s : all)
        std::printf("%s %dx%d step %llu %s viewers %d\n", s.value("name", "?").c_str(), s.value("width", 0), s.value("height", 0),
                    (unsigned long long)s.value("step", uint64_t(0)), s.value("state", "?").c_str(), s.value("viewers", 0));
    return 0;
}

json message_for(const std::vector<std::string>& words) {
    const std::string& type = words[0];
    std::vector<std::string> v(words.begin() + 1, words.end());
    json m = {{"type", type}};
    if (type == "Quality") {
        if (v.empty() || v.size() > 2) throw Error("Quality: expected QUALITY [adaptive|fixed]");
        m["value"] = {{"quality", long(parse_number(v[0], "Quality"))}, {"adaptive", v.size() < 2 || v[1] != "fixed"}};
        return m;
    }
    auto id = iris::net::message_id(type);
    if (!id) throw Error("unknown message " + type);
    using M = iris::net::MessageId;
    if (v.empty()) return m;
    if (type == "SceneUpdate" && v.size() == 1 && !v[0].empty() && v[0].front() != '{') {
        std::ifstream in(v[0]);
        if (!in) throw Error(v[0] + ": cannot read");
        std::stringstream text;
        text << in.rdbuf();
        json doc = json::parse(text.str(), nullptr, false);
        if (doc.is_discarded()) throw Error(v[0] + ": not valid JSON");
        m["value"] = doc;
        return m;
    }
    if (v.size() == 1 && !v[0].empty() && (v[0].front() == '[' || v[0].front() == '{' || v[0].front() == '"')) {
        json value = json::parse(v[0], nullptr, false);
        if (value.is_discarded()) throw Error(type + ": '" + v[0] + "' is not valid JSON");
        m["value"] = value;
        return m;
    }
    if (*id == M::DataSourceA || *id == M::DataSourceB) {
        m["value"] = v[0];
        return m;
    }
    if (*id == M::RequestImage) {
        m["value"] = {{"format", v[0]}};
        return m;
    }
    json numbers = json::array();
    for (const auto& text : v) {
        double d = parse_number(text, type);
        if (*id == M::ImageSize) numbers.push_back(long(d));
        else numbers.push_back(d);
    }
    if (*id == M::TransferFunctionA || *id == M::TransferFunctionB) {
        if (numbers.size() % 4) throw Error(type + ": expected r g b a for every entry");
        json table = json::array();
        for (size_t i = 0; i < numbers.size(); i += 4) table.push_back({numbers[i], numbers[i + 1], numbers[i + 2], numbers[i + 3]});
        m["value"] = table;
    } else {
        m["value"] = numbers.size() == 1 ? numbers[0] : numbers;
    }
    return m;
}

// Waits for the Ack of the message just sent and returns its number; frames and other texts on
// the way are dropped. An Error refuses the message, except, where `own_reports_refuse` is false,
// those the simulation sends of its own accord ("simulation: frame skipped ...").
uint64_t await_ack(iris::server::ViewerClient& client, const std::string& what, bool own_reports_refuse) {
    auto deadline = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < deadline) {
        auto in = client.receive(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()));
        if (!in) break;
        if (!in->text) continue;
        json j = json::parse(in->data, nullptr, false);
        std::string type = j.is_object() ? j.value("type", "") : "";
        if (type == "Ack") return j["seq"].get<uint64_t>();
        if (type == "Error" && (own_reports_refuse || j.value("message", "").rfind("simulation: ", 0) != 0))
            throw Error(what + "refused: " + j.value("message", "?"));
        if (type == "Closed") throw Error("the simulation ended: " + j.value("message", ""));
    }
    throw Error(client.closed() ? "the server closed the session" : what + "no answer from the server within 10 s");
}

// The answer to one message: "ack N" on stdout, or the server's error line.
int send(iris::server::ViewerClient& client, const json& message) {
    client.send(message);
    std::printf("ack %llu\n", (unsigned long long)await_ack(client, "", true));
    return 0;
}

iris::net::RgbImage decode(const iris::server::ClientFrame& f) {
    return iris::net::decode_rgb(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(f.bytes.data()), f.bytes.size()));
}

int save(iris::server::ViewerClient& client, const Options& o) {
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (ec) throw Error(o.out + ": " + ec.message());
    for (long i = 0; i < o.frames; ++i) {
        auto frame = client.receive_frame(30s);
        if (!frame) throw Error("no frame within 30 s (" + std::to_string(i) + " saved)" + (client.closed() ? ": the session closed" : ""));
        char name[64];
        std::snprintf(name, sizeof name, "frame_%05ld.png", i);
        std::filesystem::path path = std::filesystem::path(o.out) / name;
        std::ofstream out(path, std::ios::binary);
        if (frame->header.format == "png") {
            out.write(frame->bytes.data(), std::streamsize(frame->bytes.size()));
        } else {
            iris::net::RgbImage image = decode(*frame);
            std::vector<uint8_t> png = iris::net::encode_png(image.rgb.data(), image.width, image.height, 6);
            out.write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
        }
        if (!out) throw Error(path.string() + ": cannot write");
        std::printf("%s step %llu %ux%u\n", path.string().c_str(), (unsigned long long)frame->header.step, frame->header.width, frame->header.height);
    }
    return 0;
}

// Nearest-neighbour to the video's size: previews arrive at a fraction of it.
std::vector<uint8_t> fit(const iris::net::RgbImage& image, int w, int h) {
    if (image.width == w && image.height == h) return image.rgb;
    std::vector<uint8_t> out(size_t(w) * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int sx = x * image.width / w, sy = y * image.height / h;
            std::memcpy(&out[(size_t(y) * w + x) * 3], &image.rgb[(size_t(sy) * image.width + sx) * 3], 3);
        }
    return out;
}

int record(iris::server::ViewerClient& client, const Options& o) {
    auto first = client.receive_frame(30s);
    if (!first) throw Error("no frame within 30 s");
    iris::net::RgbImage image = decode(*first);
    int w = image.width * first->header.scale, h = image.height * first->header.scale;
    w += w % 2;
    h += h % 2;  // H.264 in 4:2:0 needs even sides
    std::string command = "ffmpeg -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " + std::to_string(w) + "x" +
                          std::to_string(h) + " -r " + std::to_string(o.fps) +
                          " -i - -c:v libx264 -preset veryfast -pix_fmt yuv420p -movflags +faststart '" + o.out + "'";
    if (o.out.find('\'') != std::string::npos) throw Error("--out: a name without single quotes, please");
    std::signal(SIGPIPE, SIG_IGN);
    FILE* pipe = popen(command.c_str(), "w");
    if (!pipe) throw Error("cannot start ffmpeg");
    std::vector<uint8_t> latest = fit(image, w, h);
    auto start = std::chrono::steady_clock::now();
    auto tick = std::chrono::microseconds(1000000 / o.fps);
    long written = 0, received = 1;
    long total = long(std::llround(o.seconds * o.fps));
    // Constant frame rate: at every tick the newest frame so far goes to the video.
    while (written < total) {
        auto due = start + tick * written;
        while (std::chrono::steady_clock::now() < due) {
            auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(due - std::chrono::steady_clock::now());
            auto frame = client.receive_frame(std::max(wait, 1ms));
            if (frame) {
                latest = fit(decode(*frame), w, h);
                ++received;
            } else if (client.closed()) {
                break;
            }
        }
        if (std::fwrite(latest.data(), 1, latest.size(), pipe) != latest.size()) break;
        ++written;
        if (client.closed()) break;
    }
    int status = pclose(pipe);
    if (status != 0) throw Error("ffmpeg failed writing " + o.out);
    std::printf("%s: %ld video frames at %d fps from %ld received frames\n", o.out.c_str(), written, o.fps, received);
    return 0;
}

int latency(iris::server::ViewerClient& client, const Options& o) {
    // Start from the simulation's own camera, so the commands stay near the view it shows.
    std::array<double, 3> position{0, 0, 3}, focus{0, 0, 0};
    if (auto scene = client.receive_type("SceneState", 3s)) {
        const json& camera = (*scene)["value"].value("camera", json::object());
        if (camera.contains("position")) position = camera["position"].get<std::array<double, 3>>();
        if (camera.contains("focus")) focus = camera["focus"].get<std::array<double, 3>>();
    }
    std::vector<double> ms;
    for (long i = 0; i < o.count; ++i) {
        double angle = (i % 2 ? -1 : 1) * 0.01 * double(i % 7 + 1);  // small orbits about the focus
        double dx = position[0] - focus[0], dz = position[2] - focus[2];
        json p = {focus[0] + dx * std::cos(angle) - dz * std::sin(angle), position[1], focus[2] + dx * std::sin(angle) + dz * std::cos(angle)};
        auto sent = std::chrono::steady_clock::now();
        client.send({{"type", "CameraPosition"}, {"value", p}});
        uint64_t seq = 0;
        bool acked = false, shown = false;
        auto deadline = sent + 10s;
        while (!shown && std::chrono::steady_clock::now() < deadline) {
            auto in = client.receive(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()));
            if (!in) break;
            if (in->text) {
                json j = json::parse(in->data, nullptr, false);
                std::string type = j.is_object() ? j.value("type", "") : "";
                if (type == "Ack" && !acked) {
                    seq = j["seq"].get<uint64_t>();
                    acked = true;
                } else if (type == "Error") {
                    throw Error("refused: " + j.value("message", "?"));
                }
                continue;
            }
            if (!acked) continue;
            auto frame = iris::server::parse_client_frame(in->data);
            if (frame.header.applied >= seq) {
                ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - sent).count());
                shown = true;
            }
        }
        if (!shown) throw Error("no frame showed camera command " + std::to_string(i + 1) + " within 10 s");
    }
    std::sort(ms.begin(), ms.end());
    auto at = [&](double q) { return ms[std::min(ms.size() - 1, size_t(std::ceil(q * double(ms.size())) - 1))]; };
    std::printf("latency over %zu commands: median %.1f ms, p95 %.1f ms (min %.1f, max %.1f)\n", ms.size(), at(0.5), at(0.95), ms.front(), ms.back());
    return 0;
}

// The frames a watcher gets while the camera keeps moving: CameraPosition at a steady rate (an orbit
// about the focus at a constant angular speed, as a mouse drag in the browser sends), every frame
// received on the same connection decoded as a browser would, counted in 1-s windows.
//
// Bounded sending: the plugin takes in all waiting messages at the start of each cycle and renders
// once with the last camera, so queued camera commands cost no frames; but a simulation slower than
// the rate would still collect them (server queue, the link's inbox). At most kMaxUnapplied commands
// are in flight past the newest frame's `applied` count; past that, one every kKeepMoving only, so
// that the server, which streams previews until the camera has rested 250 ms, still sees it move
// (as it does while a mouse drags), and the backlog grows by at most 10 a second of a slow frame.
constexpr uint64_t kMaxUnapplied = 16;
constexpr auto kKeepMoving = std::chrono::milliseconds(100);
constexpr double kOrbitRadiansPerSecond = 0.6;  // a drag of ~100 px/s at the browser's 0.006 rad/px

struct FpsResult {
    std::vector<long> windows;  // frames received in each whole second from the first command
    double median = 0;
    long frames = 0, commands = 0, skipped = 0;
    double decode_ms = 0, bytes = 0;
    int frame_width = 0, frame_height = 0, scale = 1, quality = 0;
    std::string format;
    bool paused = false;
};

std::array<double, 3> rotate_about(std::array<double, 3> v, std::array<double, 3> k, double angle) {
    double n = std::sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]);
    if (n == 0) k = {0, 1, 0};
    else k = {k[0] / n, k[1] / n, k[2] / n};
    double c = std::cos(angle), s = std::sin(angle), d = (k[0] * v[0] + k[1] * v[1] + k[2] * v[2]) * (1 - c);
    std::array<double, 3> x = {k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]};
    return {v[0] * c + x[0] * s + k[0] * d, v[1] * c + x[1] * s + k[1] * d, v[2] * c + x[2] * s + k[2] * d};
}

void set_quality(iris::server::ViewerClient& client, int quality, bool adaptive) {
    client.send({{"type", "Quality"}, {"value", {{"quality", quality}, {"adaptive", adaptive}}}});
    await_ack(client, "Quality: ", false);
}

int fps(iris::server::ViewerClient& client, const Options& o) {
    using Clock = std::chrono::steady_clock;
    FpsResult r;
    // The simulation's camera and state, from what the server sends a new watcher.
    std::array<double, 3> position{0, 0, 3}, focus{0, 0, 0}, up{0, 1, 0};
    bool have_scene = false, have_state = false;
    auto hello = Clock::now() + 3s;
    while ((!have_scene || !have_state) && Clock::now() < hello) {
        auto in = client.receive(std::chrono::duration_cast<std::chrono::milliseconds>(hello - Clock::now()));
        if (!in) break;
        if (!in->text) continue;
        json j = json::parse(in->data, nullptr, false);
        std::string type = j.is_object() ? j.value("type", "") : "";
        if (type == "SceneState" && j["value"].is_object()) {
            const json& camera = j["value"].value("camera", json::object());
            if (camera.contains("position")) position = camera["position"].get<std::array<double, 3>>();
            if (camera.contains("focus")) focus = camera["focus"].get<std::array<double, 3>>();
            if (camera.contains("up")) up = camera["up"].get<std::array<double, 3>>();
            have_scene = true;
        } else if (type == "SimState" && j["value"].is_object()) {
            r.paused = j["value"].value("paused", false);
            have_state = true;
        } else if (type == "Closed") {
            throw Error("the simulation ended: " + j.value("message", ""));
        }
    }
    if (o.fixed) set_quality(client, o.quality, false);
    const std::array<double, 3> offset{position[0] - focus[0], position[1] - focus[1], position[2] - focus[2]};

    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate));
    const long whole_seconds = long(std::floor(o.seconds));
    r.windows.assign(size_t(whole_seconds), 0);
    uint64_t first_seq = 0, last_seq = 0, applied = 0;
    long acks = 0;
    double decode_sum = 0, bytes_sum = 0;
    const auto start = Clock::now(), end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
    auto next = start, last_sent = start - kKeepMoving;
    while (Clock::now() < end) {
        auto now = Clock::now();
        uint64_t in_flight = uint64_t(r.commands - acks) + (last_seq > applied ? last_seq - applied : 0);
        bool open = in_flight < kMaxUnapplied || now - last_sent >= kKeepMoving;
        if (now >= next && open) {
            double angle = kOrbitRadiansPerSecond * std::chrono::duration<double>(now - start).count();
            std::array<double, 3> p = rotate_about(offset, up, angle);
            client.send({{"type", "CameraPosition"}, {"value", {focus[0] + p[0], focus[1] + p[1], focus[2] + p[2]}}});
            ++r.commands;
            last_sent = now;
            // Behind schedule (a slow send, a full window): go on from now rather than catch up in a burst.
            next = std::max(next + period, now);
            continue;
        }
        auto until = std::min(now >= next ? last_sent + kKeepMoving : next, end);  // a full window: a frame, or the next keep-moving command
        auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(until - now);
        auto in = client.receive(std::max(wait, 1ms));
        if (!in) {
            if (client.closed()) throw Error("the server closed the session: " + client.close_reason());
            continue;
        }
        auto arrived = Clock::now();
        if (in->text) {
            json j = json::parse(in->data, nullptr, false);
            std::string type = j.is_object() ? j.value("type", "") : "";
            if (type == "Ack") {
                last_seq = j["seq"].get<uint64_t>();
                if (!first_seq) first_seq = last_seq;
                ++acks;
            } else if (type == "Error") {
                std::string line = j.value("message", "?");
                if (line.rfind("simulation: ", 0) != 0) throw Error("refused: " + line);
                ++r.skipped;  // the simulation's own report (a skipped frame): counted, not fatal
            } else if (type == "SimState" && j["value"].is_object()) {
                r.paused = j["value"].value("paused", r.paused);
            } else if (type == "Closed") {
                throw Error("the simulation ended: " + j.value("message", ""));
            }
            continue;
        }
        auto frame = iris::server::parse_client_frame(in->data);
        auto t0 = Clock::now();
        iris::net::RgbImage image = decode(frame);
        double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        applied = std::max(applied, frame.header.applied);
        // Only frames rendered with at least one of this run's commands count.
        if (!first_seq || frame.header.applied < first_seq) continue;
        long window = long(std::chrono::duration<double>(arrived - start).count());
        if (window < whole_seconds) ++r.windows[size_t(window)];
        ++r.frames;
        decode_sum += ms;
        bytes_sum += double(frame.bytes.size());
        r.frame_width = image.width;
        r.frame_height = image.height;
        r.scale = int(frame.header.scale);
        r.quality = int(frame.header.quality);
        r.format = frame.header.format;
    }
    if (o.fixed) set_quality(client, o.quality, true);
    if (r.frames == 0) throw Error("no frame rendered with the camera commands within " + std::to_string(whole_seconds) + " s");
    std::vector<long> sorted = r.windows;
    std::sort(sorted.begin(), sorted.end());
    size_t n = sorted.size();
    r.median = n % 2 ? double(sorted[n / 2]) : 0.5 * double(sorted[n / 2 - 1] + sorted[n / 2]);
    r.decode_ms = decode_sum / double(r.frames);
    r.bytes = bytes_sum / double(r.frames);

    std::string frames = std::to_string(r.frame_width) + "x" + std::to_string(r.frame_height);
    std::string image = std::to_string(r.frame_width * r.scale) + "x" + std::to_string(r.frame_height * r.scale);
    std::printf("fps over %ld s: median %.1f frames/s (min %ld, max %ld); decode %.2f ms mean; %.0f bytes mean per frame; "
                "%s frames of %s %s q%d; %ld commands at %g Hz; %s\n",
                whole_seconds, r.median, sorted.front(), sorted.back(), r.decode_ms, r.bytes, frames.c_str(), image.c_str(),
                r.format.c_str(), r.quality, r.commands, o.rate, r.paused ? "paused" : "running");
    if (o.json) {
        json j = {{"seconds", whole_seconds}, {"rate_hz", o.rate}, {"fps_median", r.median}, {"fps_min", sorted.front()},
                  {"fps_max", sorted.back()}, {"windows", r.windows}, {"frames", r.frames}, {"decode_ms_mean", r.decode_ms},
                  {"bytes_mean", r.bytes}, {"frame_width", r.frame_width}, {"frame_height", r.frame_height},
                  {"scale", r.scale}, {"format", r.format}, {"quality", r.quality}, {"commands", r.commands},
                  {"fixed", o.fixed}, {"paused", r.paused}, {"simulation_errors", r.skipped}};
        std::printf("%s\n", j.dump().c_str());
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    Options o = parse(argc, argv);
    try {
        std::string host;
        uint16_t port = 0;
        iris::server::parse_server_url(o.server, host, port);
        if (o.command == "list") return list(host, port, o.token);
        json message;
        if (o.command == "send") message = message_for(o.values);
        iris::server::ViewerClient client(host, port, o.sim, o.token);
        if (o.command == "send") return send(client, message);
        if (o.command == "save") return save(client, o);
        if (o.command == "record") return record(client, o);
        if (o.command == "fps") return fps(client, o);
        return latency(client, o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "iris-client: %s\n", e.what());
        return 1;
    }
}
