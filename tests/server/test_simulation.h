// A stand-in simulation for tests of the server and clients: the real SimLink and codecs, a
// synthetic frame whose colours follow the camera, and the steering state a real plugin keeps
// (scene, pause, PNG writer flag, stream settings). Every message it takes in is recorded.
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>
#include <vector>

#include "core/scene.h"
#include "net/image_codec.h"
#include "net/payloads.h"
#include "net/sim_link.h"

namespace iris::test {

class TestSimulation {
public:
    TestSimulation(uint16_t port, std::string name, int width = 64, int height = 48, int fps = 50, std::string secret = "sim-secret")
        : name_(std::move(name)), width_(width), height_(height), period_(std::chrono::microseconds(1000000 / fps)) {
        scene_.width = width;
        scene_.height = height;
        net::SimLink::Options options;
        options.port = port;
        options.retry_min = std::chrono::milliseconds(20);
        options.retry_max = std::chrono::milliseconds(200);
        options.secret = std::move(secret);
        link_ = std::make_unique<net::SimLink>(options, [this] { return introduction(); });
        thread_ = std::thread([this] { run(); });
    }
    ~TestSimulation() { stop(); }
    void stop() {
        if (!running_.exchange(false)) return;
        thread_.join();
        link_->close();
    }

    net::SimLink& link() { return *link_; }
    std::vector<net::Message> received() {
        std::lock_guard lock(mutex_);
        return received_;
    }
    uint64_t step() const { return step_.load(); }
    bool paused() const { return paused_.load(); }

private:
    std::vector<net::Message> introduction() {
        std::lock_guard lock(mutex_);
        return {net::make_text(net::MessageId::VisName, name_),
                net::make_image_size({uint32_t(width_), uint32_t(height_)}),
                net::make_text(net::MessageId::AvailableDataSource, "E_magnitude"),
                net::make_text(net::MessageId::AvailableDataSource, "B_magnitude"),
                net::make_box(net::MessageId::VisibleSimulationArea, {0, 0, 0, 1e-5f, 2e-5f, 1e-5f}),
                net::make_json_text(net::MessageId::SceneState, scene_to_json(scene_)),
                net::make_sim_state(state_locked())};
    }
    net::SimState state_locked() const { return {paused_.load(), png_writer_, step_.load(), false}; }

    void apply(const net::Message& m, bool& changed, std::vector<net::ImageRequest>& requests) {
        using M = net::MessageId;
        std::lock_guard lock(mutex_);
        received_.push_back(m);
        changed = true;
        switch (m.id) {
        case M::CameraPosition:
            scene_.camera.position = net::decode_vec3(m);
            scene_.camera_set = true;
            link_->send(net::make_json_text(M::SceneState, scene_to_json(scene_)));
            break;
        case M::SceneUpdate:
            try {
                apply_scene_update(scene_, std::string(m.payload.begin(), m.payload.end()));
                link_->send(net::make_json_text(M::SceneState, scene_to_json(scene_)));
            } catch (const iris::Error& e) {
                link_->send(net::make_error(e.what()));
            }
            break;
        case M::SimPause: paused_ = true; link_->send(net::make_sim_state(state_locked())); break;
        case M::SimPlay: paused_ = false; link_->send(net::make_sim_state(state_locked())); break;
        case M::PngWriterOn: png_writer_ = true; link_->send(net::make_sim_state(state_locked())); break;
        case M::PngWriterOff: png_writer_ = false; link_->send(net::make_sim_state(state_locked())); break;
        case M::StreamSettings: settings_ = net::decode_stream_settings(m); break;
        case M::RequestImage: requests.push_back(net::decode_image_request(m)); break;
        case M::RequestDataSources:
            link_->send(net::make_text(M::AvailableDataSource, "E_magnitude"));
            link_->send(net::make_text(M::AvailableDataSource, "B_magnitude"));
            break;
        default: break;
        }
    }

    void send_frame(const std::string& format, uint32_t request) {
        net::StreamSettings s;
        Vec3 camera;
        {
            std::lock_guard lock(mutex_);
            s = settings_;
            camera = scene_.camera.position;
        }
        int scale = request ? 1 : s.scale;
        int w = std::max(1, width_ / scale), h = std::max(1, height_ / scale);
        std::vector<uint8_t> rgb(size_t(w) * h * 3);
        auto channel = [](float v) { return uint8_t(int(std::fabs(v) * 40.0f) % 256); };
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                uint8_t* p = &rgb[(size_t(y) * w + x) * 3];
                p[0] = uint8_t(channel(camera.x) + x);
                p[1] = uint8_t(channel(camera.y) + y);
                p[2] = channel(camera.z);
            }
        net::ImageHeader header;
        header.step = step_.load();
        header.width = uint32_t(w);
        header.height = uint32_t(h);
        header.format = format;
        header.quality = s.quality;
        header.scale = scale;
        header.applied = link_->applied();
        header.request = request;
        header.dropped = link_->frames_dropped();
        std::vector<uint8_t> bytes = format == "png" ? net::encode_png(rgb.data(), w, h) : net::encode_jpeg(rgb.data(), w, h, s.quality);
        link_->send_frame(net::make_image(header, bytes));
    }

    void run() {
        while (running_.load()) {
            auto next = std::chrono::steady_clock::now() + period_;
            bool changed = false;
            std::vector<net::ImageRequest> requests;
            for (auto& r : link_->poll()) apply(r.message, changed, requests);
            for (auto& r : requests) send_frame(r.format, r.request);
            if (!paused_.load()) {
                ++step_;
                link_->send(net::make_time_step(step_.load()));
            }
            // Like the plugin: a frame when data or state changed.
            if (!paused_.load() || changed) {
                std::string format;
                {
                    std::lock_guard lock(mutex_);
                    format = settings_.format;
                }
                send_frame(format, 0);
            }
            std::this_thread::sleep_until(next);
        }
    }

    std::string name_;
    int width_, height_;
    std::chrono::microseconds period_;
    std::mutex mutex_;
    Scene scene_;
    net::StreamSettings settings_;
    bool png_writer_ = false;
    std::atomic<bool> paused_{false};
    std::atomic<uint64_t> step_{0};
    std::vector<net::Message> received_;
    std::unique_ptr<net::SimLink> link_;
    std::atomic<bool> running_{true};
    std::thread thread_;
};

}  // namespace iris::test
