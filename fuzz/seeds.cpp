// Writes the seed corpora of the message fuzz targets (framing, payloads, client_messages, steering)
// with the real encoders, so that every seed is a message the product really sends:
//   fuzz_seeds DIR        (DIR/framing/, DIR/payloads/, ... are created; existing seeds of the same name replaced)
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/scene.h"
#include "insitu/steering.h"
#include "net/framing.h"
#include "net/image_codec.h"
#include "net/json_messages.h"
#include "net/payloads.h"

namespace {

using namespace iris;
using namespace iris::net;
using json = nlohmann::json;
namespace fs = std::filesystem;

fs::path root;

void write(const std::string& target, const std::string& name, const std::vector<uint8_t>& bytes) {
    fs::create_directories(root / target);
    std::ofstream(root / target / name, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}
void write(const std::string& target, const std::string& name, const std::string& text) {
    write(target, name, std::vector<uint8_t>(text.begin(), text.end()));
}

std::vector<uint8_t> stream_of(const std::vector<Message>& messages) {
    std::vector<uint8_t> out;
    for (const Message& m : messages) append_frame(out, m.id, m.payload);
    return out;
}

// framing's input: 4 bytes choosing the chunking (low two bits: the decoder's ceiling), then the stream.
std::vector<uint8_t> with_seed(uint32_t seed, const std::vector<uint8_t>& stream) {
    std::vector<uint8_t> out(4);
    for (int i = 0; i < 4; ++i) out[size_t(i)] = uint8_t(seed >> (8 * i));
    out.insert(out.end(), stream.begin(), stream.end());
    return out;
}

Message image(const std::string& format, int w, int h) {
    std::vector<uint8_t> rgb(size_t(w) * size_t(h) * 3);
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = uint8_t(i * 37);
    std::vector<uint8_t> bytes = format == "png" ? encode_png(rgb.data(), w, h) : encode_jpeg(rgb.data(), w, h, 80);
    ImageHeader header;
    header.step = 1200;
    header.time_s = 2.1e-13;
    header.width = uint32_t(w);
    header.height = uint32_t(h);
    header.format = format;
    header.applied = 3;
    header.timings = {4.1, 1.2, 2.0, 7.9};
    return make_image(header, bytes);
}

Table ramp(size_t n) {
    Table t(n);
    for (size_t i = 0; i < n; ++i) {
        float v = float(i) / float(n - 1);
        t[i] = {v, 1 - v, 0.5f, v * v};
    }
    return t;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: fuzz_seeds DIR\n");
        return 2;
    }
    root = argv[1];
    Scene scene = insitu::initial_scene("E_magnitude", 96, 64, {8, 64, 8}, {1e-6f, 1e-6f, 1e-6f});
    std::string scene_text = scene_to_json(scene);
    const std::string update = R"({"camera": {"position": [1e-5, 2e-5, 3e-5]}, "mode": "mip", "sources": [{"range": [0, 1e12]}]})";

    // Sim -> server, in the order of an introduction, then a frame of each format.
    std::vector<Message> from_sim = {
        make_text(MessageId::VisName, "lwfa-run_1.2"),
        make_image_size({96, 64}),
        make_text(MessageId::AvailableDataSource, "E_magnitude"),
        make_text(MessageId::AvailableDataSource, "density"),
        make_box(MessageId::VisibleSimulationArea, {0, 0, 0, 8e-6f, 6.4e-5f, 8e-6f}),
        make_json_text(MessageId::SceneState, scene_text),
        make_sim_state({false, false, 1200, false}),
        make_time_step(1200),
        image("jpeg", 16, 8),
        image("png", 16, 8),
        make_error("SceneUpdate: unknown key \"colour\""),
        make_empty(MessageId::CloseConnection),
    };
    // Server -> sim: every steering message the server forwards, and its own.
    std::vector<Message> from_server = {
        make_stream_settings({"jpeg", 85, 1}),
        make_vec3(MessageId::CameraPosition, {1e-5f, 2e-5f, -3e-5f}),
        make_vec3(MessageId::CameraFocalPoint, {4e-6f, 3.2e-5f, 4e-6f}),
        make_scalar(MessageId::Weighting, 0.25f),
        make_table(MessageId::TransferFunctionA, ramp(2)),
        make_text(MessageId::DataSourceB, "density"),
        make_table(MessageId::TransferFunctionB, ramp(16)),
        make_text(MessageId::DataSourceA, "B_magnitude"),
        make_box(MessageId::Clipping, {0, 0.25f, 0, 1, 0.75f, 1}),
        make_vec3(MessageId::BackgroundColor, {0.1f, 0.2f, 0.3f}),
        make_empty(MessageId::CompositingModeMIP),
        make_empty(MessageId::CompositingModeIsoSurface),
        make_scalar(MessageId::IsoSurfaceValue, 0.3f),
        make_empty(MessageId::CompositingModeAlphaBlend),
        make_json_text(MessageId::SceneUpdate, update),
        make_empty(MessageId::SimPause),
        make_empty(MessageId::SimPlay),
        make_empty(MessageId::PngWriterOn),
        make_empty(MessageId::PngWriterOff),
        make_empty(MessageId::RequestDataSources),
        make_image_request({"png", 7}),
        make_image_size({320, 240}),
        make_stream_settings({"jpeg", 60, 2}),
        make_text(MessageId::DataSourceB, ""),
        make_error("Image: header says 16x8, the jpeg is 8x8"),
    };
    std::vector<Message> udp = {make_empty(MessageId::ListVisualizations), make_count(2),
                                make_text(MessageId::VisRivURI, "ws://127.0.0.1:8080/ws?sim=lwfa")};

    // payloads: the id byte, then the payload.
    int n = 0;
    for (const auto* list : {&from_sim, &from_server, &udp})
        for (const Message& m : *list) {
            std::vector<uint8_t> bytes{uint8_t(m.id)};
            bytes.insert(bytes.end(), m.payload.begin(), m.payload.end());
            char name[64];
            std::snprintf(name, sizeof name, "%02d_%s", n++, message_name(m.id).c_str());
            write("payloads", name, bytes);
        }

    // The simulation's secret, first on every connection (kept apart: the numbered names stay).
    Message authenticate = make_authenticate({0x1234567890abcdefull, "0123456789abcdef0123456789abcdef"});
    std::vector<uint8_t> auth_bytes{uint8_t(authenticate.id)};
    auth_bytes.insert(auth_bytes.end(), authenticate.payload.begin(), authenticate.payload.end());
    write("payloads", "auth_Authenticate", auth_bytes);

    // framing: whole conversations, chunked three ways, and the stream's faults.
    std::vector<uint8_t> sim_stream = stream_of(from_sim), server_stream = stream_of(from_server);
    write("framing", "sim_to_server", with_seed(0x9e3779b8u, sim_stream));
    std::vector<uint8_t> authenticated = encode_frame(authenticate);
    authenticated.insert(authenticated.end(), sim_stream.begin(), sim_stream.end());
    write("framing", "sim_authenticated", with_seed(0x9e3779bau, authenticated));
    write("framing", "sim_unnamed_ceiling", with_seed(0x9e3779b9u, stream_of({from_sim[0], from_sim[1], from_sim[8]})));
    write("framing", "server_to_sim", with_seed(0x2545f491u, server_stream));
    std::vector<uint8_t> unknown = stream_of({make_empty(MessageId::SimPlay)});
    std::vector<uint8_t> unknown_frame{77, 0, 0, 0, 3, 0, 0, 0, 1, 2, 3};
    unknown.insert(unknown.begin(), unknown_frame.begin(), unknown_frame.end());
    write("framing", "unknown_id", with_seed(4, unknown));
    std::vector<uint8_t> over{uint8_t(MessageId::SceneUpdate), 0, 0, 0, 1, 0, 0x10, 0};  // 1 MiB + 1
    write("framing", "over_the_limit", with_seed(8, over));
    std::vector<uint8_t> cut(sim_stream.begin(), sim_stream.begin() + std::ptrdiff_t(sim_stream.size() / 2));
    write("framing", "cut_short", with_seed(0x7f4a7c15u, cut));

    // steering: what the plugin's link receives, one message at a time and a whole session.
    n = 0;
    for (const Message& m : from_server) {
        char name[64];
        std::snprintf(name, sizeof name, "%02d_%s", n++, message_name(m.id).c_str());
        write("steering", name, encode_frame(m));
    }
    write("steering", "session", server_stream);

    // client_messages: the WebSocket text of every message a client sends (PROTOCOL.md §2).
    n = 0;
    for (const Message& m : from_server) {
        if (m.id == MessageId::StreamSettings) continue;  // the server's own (a client's is refused)
        json j = message_to_json(m);
        if (m.id == MessageId::RequestImage) j = {{"type", "RequestImage"}, {"value", {{"format", "png"}}}};
        char name[64];
        std::snprintf(name, sizeof name, "%02d_%s", n++, message_name(m.id).c_str());
        write("client_messages", name, j.dump());
    }
    write("client_messages", "Quality", json{{"type", "Quality"}, {"value", {{"quality", 85}, {"adaptive", true}}}}.dump());
    write("client_messages", "SceneUpdate_whole", json{{"type", "SceneUpdate"}, {"value", json::parse(scene_text)}}.dump(2));
    std::printf("seeds written under %s\n", root.c_str());
    return 0;
}
