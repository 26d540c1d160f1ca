#include "server/simulation.h"

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>

#include <cstdio>
#include <cstring>

#include "net/image_codec.h"
#include "net/json_messages.h"
#include "net/secret.h"
#include "server/requests.h"

namespace iris::server {

using json = nlohmann::json;
using net::MessageId;

namespace {
Text text_of(const json& j) { return std::make_shared<const std::string>(j.dump()); }
json error_json(const std::string& line) { return {{"type", "Error"}, {"message", line}}; }

bool moves_camera(const net::Message& m) {
    if (m.id == MessageId::CameraPosition || m.id == MessageId::CameraFocalPoint) return true;
    if (m.id != MessageId::SceneUpdate) return false;
    std::string_view text(reinterpret_cast<const char*>(m.payload.data()), m.payload.size());
    return text.find("\"camera\"") != std::string_view::npos;
}
}  // namespace

Simulation::Simulation(tcp::socket socket, Registry& registry, const Settings& settings, std::shared_ptr<SimulationPort> port)
    : port_(port ? std::move(port) : std::make_shared<SimulationPort>(settings)),
      socket_(std::move(socket)),
      strand_(asio::make_strand(socket_.get_executor())),
      registry_(registry),
      settings_(settings),
      preview_timer_(strand_),
      introduction_timer_(strand_),
      message_timer_(strand_),
      read_timer_(strand_),
      log_(settings.log_lines_per_s, settings.log_burst),
      error_lines_(settings.errors_per_s, settings.error_burst),
      watcher_images_(settings.watcher_images_per_s, settings.watcher_image_burst),
      quality_(settings.quality) {
    // Until Authenticate and VisName: nobody's images (or anything large) are buffered.
    decoder_.set_limit(net::kMaxUnauthenticatedPayload);
    boost::system::error_code ec;
    auto remote = socket_.remote_endpoint(ec);
    peer_ = ec ? "?" : remote.address().to_string() + ":" + std::to_string(remote.port());
    socket_.set_option(tcp::no_delay(true), ec);
}

void Simulation::start() {
    // Everything touching the timer or the socket runs on the strand: the read may finish this
    // connection (a name in use) on another thread before start() would have armed the timer.
    asio::post(strand_, [self = shared_from_this()] {
        self->introduction_timer_.expires_after(std::chrono::milliseconds(self->settings_.introduction_timeout_ms));
        self->introduction_timer_.async_wait([self](boost::system::error_code ec) {
            if (ec || self->finished_ || !self->name_.empty()) return;
            self->finish(std::string(self->authenticated_ ? "no VisName" : "no Authenticate") + " within " +
                         std::to_string(self->settings_.introduction_timeout_ms) + " ms; closed");
        });
        self->read();
    });
}

void Simulation::log(const std::string& line) {
    // An authenticated simulation has a budget of its own; strangers share one, so that none of
    // them can flood the log (or crowd a simulation's lines out of it).
    std::string text = "sim " + (name_.empty() ? peer_ : name_) + ": " + line;
    (name_.empty() ? port_->log : log_).line(text);
}

void Simulation::evict() {
    asio::post(strand_, [self = shared_from_this()] {
        if (self->finished_ || !self->name_.empty()) return;
        self->finish("let go: newer connections came that have not authenticated either");
    });
}

void Simulation::replaced() {
    asio::post(strand_, [self = shared_from_this()] { self->finish("replaced by a new connection of the same run"); });
}

void Simulation::read() {
    reading_ = true;
    socket_.async_read_some(asio::buffer(read_buffer_),
                            asio::bind_executor(strand_, [self = shared_from_this()](boost::system::error_code ec, size_t n) {
                                self->reading_ = false;
                                if (ec) {
                                    if (ec != asio::error::eof) self->finish("the connection was lost (" + ec.message() + ")");
                                    else if (self->goodbye_) self->finish("the simulation ended");
                                    else self->finish("the connection closed without CloseConnection: the simulation stopped or crashed");
                                    self->release_buffers();
                                    return;
                                }
                                self->on_read(n);
                            }));
}

void Simulation::on_read(size_t bytes) {
    if (finished_) return release_buffers();
    decoder_.feed(read_buffer_.data(), bytes);
    for (;;) {
        net::FrameDecoder::Result r = decoder_.next();
        if (r.status == net::FrameDecoder::Status::need_more) break;
        ++messages_read_;
        if (r.status == net::FrameDecoder::Status::skipped) {
            reply_error(r.error);
            continue;
        }
        if (r.status == net::FrameDecoder::Status::fatal) {
            // The stream cannot be resynchronised: say why, then close this connection only.
            reply_error(r.error);
            close_after_write_ = true;
            refused_ = true;
            close_reason_ = "closed after a protocol error: " + r.error;
            return;
        }
        handle(std::move(r.message));
        if (finished_) return release_buffers();
        if (close_after_write_) return;
    }
    account_buffered();
    watch_partial_message();
    // All simulations together buffer at most max_buffered_bytes of messages under way: past it, a
    // connection holding more than its share waits (TCP holds its sender back), the others go on.
    const int receiving = std::max(1, port_->receiving.load());
    if (port_->buffered.load() > settings_.max_buffered_bytes && counted_ > settings_.max_buffered_bytes / size_t(receiving)) {
        read_timer_.expires_after(std::chrono::milliseconds(10));
        read_timer_.async_wait([self = shared_from_this()](boost::system::error_code ec) {
            if (ec || self->finished_) return;
            self->on_read(0);
        });
        return;
    }
    read();
}

void Simulation::account_buffered() {
    size_t now = decoder_.buffered();
    if (now != counted_) {
        if (now > counted_) port_->buffered += now - counted_;
        else port_->buffered -= counted_ - now;
        if (counted_ == 0 && now > 0) ++port_->receiving;
        if (counted_ > 0 && now == 0) --port_->receiving;
        counted_ = now;
    }
}

// A message begun must be complete within message_timeout_ms: a simulation that starts a 64 MiB
// image and never finishes it would hold the bytes (and its place) for ever.
void Simulation::watch_partial_message() {
    if (decoder_.buffered() == 0) {
        if (partial_since_ != ~uint64_t(0)) message_timer_.cancel();
        partial_since_ = ~uint64_t(0);
        return;
    }
    if (partial_since_ == messages_read_) return;  // the same message is still under way
    partial_since_ = messages_read_;
    message_timer_.expires_after(std::chrono::milliseconds(settings_.message_timeout_ms));
    message_timer_.async_wait([self = shared_from_this(), started = messages_read_](boost::system::error_code ec) {
        if (ec || self->finished_ || self->messages_read_ != started || self->decoder_.buffered() == 0) return;
        // (finish gives the buffers back, or the read under way does once the close ends it)
        self->finish("a message begun " + std::to_string(self->settings_.message_timeout_ms) + " ms ago is still not complete; closed");
    });
}

void Simulation::reply_error(const std::string& line) {
    log("refused: " + line);
    queue(net::make_error(line));
}

void Simulation::refuse_and_close(const std::string& line) {
    queue(net::make_error(line));  // logged once, when the connection closes
    close_after_write_ = true;
    refused_ = true;
    close_reason_ = "refused: " + line;
}

void Simulation::handle(net::Message m) {
    if (!authenticated_) {
        if (m.id == MessageId::Authenticate) return authenticate(m);
        return refuse_and_close(net::message_name(m.id) + ": authenticate first (Authenticate with the simulation secret: "
                                                        "iris-sim --insitu.token or --insitu.tokenfile); closed");
    }
    if (name_.empty()) {
        if (m.id == MessageId::VisName) return introduce(m);
        if (m.id != MessageId::Error) reply_error(net::message_name(m.id) + ": send VisName first");
        return;
    }
    if (m.id == MessageId::Image) {
        try {
            on_frame(m);
        } catch (const net::ProtocolError& e) {
            reply_error(e.what());
        }
        return;
    }
    try {
        net::validate(m, net::Sender::simulation);
    } catch (const net::ProtocolError& e) {
        if (m.id == MessageId::Error) log(std::string("sent a malformed Error: ") + e.what());  // never answered
        else reply_error(e.what());
        return;
    }
    switch (m.id) {
    case MessageId::VisName: reply_error("VisName: already introduced as " + name_); break;
    case MessageId::Authenticate: reply_error("Authenticate: already authenticated"); break;
    case MessageId::ImageSize: {
        net::ImageSize size = net::decode_image_size(m);
        width_ = size.width;
        height_ = size.height;
        broadcast(simulation_message());
        break;
    }
    case MessageId::TimeStep: step_ = net::decode_time_step(m); break;
    case MessageId::AvailableDataSource: {
        std::string source = net::decode_text(m);
        if (std::find(sources_.begin(), sources_.end(), source) == sources_.end()) {
            if (sources_.size() >= kMaxSources) {
                reply_error("AvailableDataSource: more than " + std::to_string(kMaxSources) + " sources");
                break;
            }
            sources_.push_back(source);
        }
        broadcast({{"type", "AvailableDataSource"}, {"value", source}});
        break;
    }
    case MessageId::VisibleSimulationArea: {
        net::Box box = net::decode_box(m);
        std::copy(box.begin(), box.end(), area_.begin());
        have_area_ = true;
        broadcast(simulation_message());
        break;
    }
    case MessageId::SceneState: {
        scene_text_.assign(m.payload.begin(), m.payload.end());
        scene_ = parse_scene(scene_text_);  // validate() parsed it already
        broadcast({{"type", "SceneState"}, {"value", json::parse(scene_text_)}});
        break;
    }
    case MessageId::SimState: {
        state_ = net::decode_sim_state(m);
        have_state_ = true;
        goodbye_ |= state_.finished;
        step_ = state_.step;
        broadcast({{"type", "SimState"}, {"value", net::to_json(state_)}});
        break;
    }
    case MessageId::Error: forward_error(net::decode_text(m)); break;
    case MessageId::CloseConnection:
        goodbye_ = true;
        finish("the simulation ended");
        return;
    default: break;  // validate() let through only the messages above
    }
    update_summary();
}

// A simulation's Error lines go to its viewers at most errors_per_s (after a burst), marked as the
// simulation's (a client tells them from answers to its own messages); the others are counted.
void Simulation::forward_error(const std::string& line) {
    log("reports: " + line);
    if (!error_lines_.take()) {
        ++errors_left_out_;
        return;
    }
    std::string text = "simulation: " + line;
    if (errors_left_out_) text += " (" + std::to_string(errors_left_out_) + " earlier errors of the simulation left out)";
    errors_left_out_ = 0;
    broadcast({{"type", "Error"}, {"message", net::one_line(text)}, {"source", "simulation"}});
}

void Simulation::authenticate(const net::Message& m) {
    net::Authentication a;
    try {
        a = net::decode_authenticate(m);
    } catch (const net::ProtocolError& e) {
        return refuse_and_close(std::string(e.what()) + "; closed");
    }
    if (!net::same_secret(a.secret, settings_.sim_secret))
        return refuse_and_close("Authenticate: wrong simulation secret (iris-server prints it as sim-token, or writes "
                                "--sim-token-file); closed");
    authenticated_ = true;
    run_ = a.run;
}

void Simulation::introduce(const net::Message& m) {
    std::string name;
    try {
        net::validate(m, net::Sender::simulation);
        name = net::decode_text(m);
    } catch (const net::ProtocolError& e) {
        reply_error(e.what());
        return;
    }
    slot_ = port_->authenticated.take();
    if (!slot_)
        return refuse_and_close("VisName: " + std::to_string(port_->authenticated.max()) +
                                " simulations are connected, the most this server takes; closed");
    std::shared_ptr<Simulation> old;
    switch (registry_.claim(name, shared_from_this(), run_, &old)) {
    case Registry::Claim::taken: break;
    case Registry::Claim::taken_back:
        // The same run again: its old connection was lost without the server noticing yet.
        if (old) old->replaced();
        break;
    case Registry::Claim::in_use:
        slot_.reset();
        return refuse_and_close("VisName: the name " + name + " is in use by a connected simulation; closed");
    }
    port_->probation.leave(this);
    name_ = name;
    decoder_.set_limit(net::kMaxImagePayload);
    update_summary();
    log("connected from " + peer_);
    send_stream_settings(false);
}

void Simulation::on_frame(const net::Message& m) {
    net::ImageView view = net::decode_image(m);  // the header, and the file's structure
    if (settings_.frame_check == net::FrameCheck::decode)
        if (std::string problem = net::encoded_image_problem(view.bytes, view.header.format, view.header.width, view.header.height,
                                                             net::FrameCheck::decode);
            !problem.empty())
            throw net::ProtocolError("Image: " + problem);
    auto now = std::chrono::steady_clock::now();
    frame_times_.push_back(now);
    while (!frame_times_.empty() && now - frame_times_.front() > std::chrono::seconds(1)) frame_times_.pop_front();
    json header = view.header_json;
    header["fps"] = double(frame_times_.size());
    std::string text = header.dump();
    // One buffer per frame in the WebSocket form, shared by every viewer that sends it.
    auto frame = std::make_shared<std::vector<uint8_t>>();
    frame->resize(4 + text.size() + view.bytes.size());
    uint32_t length = uint32_t(text.size());
    std::memcpy(frame->data(), &length, 4);
    std::memcpy(frame->data() + 4, text.data(), text.size());
    std::memcpy(frame->data() + 4 + text.size(), view.bytes.data(), view.bytes.size());
    step_ = view.header.step;
    update_summary();
    if (view.header.request != 0) {
        // Only for its requester; one whose requester has gone (or gave up) goes to nobody, so that
        // a requested PNG never becomes everybody's latest frame.
        auto it = requests_.find(view.header.request);
        if (it != requests_.end()) {
            if (auto viewer = it->second.viewer.lock()) viewer->send_frame(frame, true);
            requests_.erase(it);
        }
        return;
    }
    latest_frame_ = frame;
    {
        std::lock_guard lock(summary_mutex_);
        picture_ = {frame, 4 + text.size(), view.header.format, view.header.step};
    }
    for (auto& weak : viewers_)
        if (auto viewer = weak.lock()) viewer->send_frame(frame, false);
}

void Simulation::queue(const net::Message& m) {
    if (finished_) return;
    // Steering stops at kMaxQueuedBytes; only error replies and settings go past it. A peer that
    // sends without ever reading would grow this queue through them: it is let go instead.
    if (outgoing_bytes_ > 2 * kMaxQueuedBytes) return finish("the simulation does not read what the server sends; closed");
    auto bytes = std::make_shared<std::vector<uint8_t>>(net::encode_frame(m));
    outgoing_bytes_ += bytes->size();
    outgoing_.push_back(std::move(bytes));
    ++sent_;
    write();
}

void Simulation::write() {
    if (writing_ || outgoing_.empty() || finished_) return;
    writing_ = true;
    // The handler holds the buffer: finish() may clear the queue while the write is under way.
    std::shared_ptr<std::vector<uint8_t>> bytes = outgoing_.front();
    asio::async_write(socket_, asio::buffer(*bytes),
                      asio::bind_executor(strand_, [self = shared_from_this(), bytes](boost::system::error_code ec, size_t) {
                          self->writing_ = false;
                          if (self->finished_) return;
                          if (ec) return self->finish("the connection was lost (" + ec.message() + ")");
                          self->outgoing_bytes_ -= self->outgoing_.front()->size();
                          self->outgoing_.pop_front();
                          if (self->outgoing_.empty() && self->close_after_write_)
                              return self->refused_ && !self->reading_ ? self->close_gracefully() : self->finish(self->close_reason_);
                          self->write();
                      }));
}

void Simulation::finish(const std::string& why) {
    if (finished_) return;
    finished_ = true;
    log(why);
    const bool lost = !goodbye_;
    if (!name_.empty()) {
        SimulationSummary last;
        {
            std::lock_guard lock(summary_mutex_);
            last = summary_;
        }
        registry_.finish(name_, this, last, lost);
        broadcast({{"type", "Closed"}, {"message", why}});
    }
    // What is left of a finished simulation is its summary: everything else, and its place under
    // the connection limit, goes now, not when the last viewer closes its session.
    viewers_.clear();
    requests_.clear();
    latest_frame_.reset();
    outgoing_.clear();
    scene_ = Scene{};
    std::string().swap(scene_text_);
    frame_times_.clear();
    slot_.reset();
    preview_timer_.cancel();
    introduction_timer_.cancel();
    message_timer_.cancel();
    read_timer_.cancel();
    port_->probation.leave(this);
    boost::system::error_code ec;
    socket_.shutdown(tcp::socket::shutdown_both, ec);
    socket_.close(ec);
    if (!reading_) release_buffers();  // else once the read, cancelled by the close, returns
    std::lock_guard lock(summary_mutex_);
    picture_ = Picture{};
    summary_.state = lost ? "lost" : "finished";
    summary_.viewers = 0;
}

// After a refusal the peer may still be sending (the rest of its introduction): closing with unread
// bytes would reset the connection, and a reset may discard the Error before the peer reads it. So
// the server says no more, reads and drops what comes for at most a second, then closes.
void Simulation::close_gracefully() {
    boost::system::error_code ec;
    socket_.shutdown(tcp::socket::shutdown_send, ec);
    message_timer_.cancel();
    read_timer_.expires_after(std::chrono::seconds(1));
    read_timer_.async_wait([self = shared_from_this()](boost::system::error_code wait_error) {
        if (!wait_error) self->finish(self->close_reason_);
    });
    drain();
}

void Simulation::drain() {
    if (finished_) return;
    reading_ = true;
    socket_.async_read_some(asio::buffer(read_buffer_),
                            asio::bind_executor(strand_, [self = shared_from_this()](boost::system::error_code ec, size_t) {
                                self->reading_ = false;
                                if (!ec && !self->finished_) return self->drain();
                                self->finish(self->close_reason_);
                                self->release_buffers();
                            }));
}

void Simulation::release_buffers() {
    std::vector<uint8_t>().swap(read_buffer_);
    decoder_ = net::FrameDecoder();
    account_buffered();
}

void Simulation::stop() {
    asio::post(strand_, [self = shared_from_this()] {
        if (self->finished_) return;
        self->broadcast({{"type", "Closed"}, {"message", "the server stops"}});
        self->queue(net::make_empty(MessageId::CloseConnection));
        self->close_after_write_ = true;
        self->close_reason_ = "the server stops";
    });
}

void Simulation::broadcast(const json& message) {
    Text text = text_of(message);
    std::erase_if(viewers_, [](const std::weak_ptr<Viewer>& w) { return w.expired(); });
    for (auto& weak : viewers_)
        if (auto viewer = weak.lock()) viewer->send_text(text);
}

void Simulation::send_to(const std::shared_ptr<Viewer>& viewer, const json& message) {
    // An Error sent to one viewer answers its message: counted against it (Viewer::send_refusal).
    if (message.value("type", "") == "Error") viewer->send_refusal(text_of(message));
    else viewer->send_text(text_of(message));
}

json Simulation::simulation_message() const {
    json area = json::array();
    if (have_area_)
        for (float v : area_) area.push_back(v);
    return {{"type", "Simulation"},
            {"value", {{"name", name_}, {"width", width_}, {"height", height_}, {"sources", sources_}, {"area", area}}}};
}

void Simulation::update_summary() {
    std::lock_guard lock(summary_mutex_);
    summary_.name = name_;
    summary_.width = width_;
    summary_.height = height_;
    summary_.step = step_;
    if (finished_) summary_.state = goodbye_ ? "finished" : "lost";
    else summary_.state = have_state_ && state_.finished ? "finished" : (have_state_ && state_.paused ? "paused" : "running");
    summary_.viewers = viewers_.size();
    summary_.sources = sources_;
}

Simulation::Picture Simulation::latest_picture() const {
    std::lock_guard lock(summary_mutex_);
    return picture_;
}

SimulationSummary Simulation::summary() const {
    std::lock_guard lock(summary_mutex_);
    return summary_;
}

void Simulation::attach(std::shared_ptr<Viewer> viewer) {
    asio::post(strand_, [self = shared_from_this(), viewer] {
        if (self->finished_) {
            self->send_to(viewer, {{"type", "Closed"}, {"message", "the simulation ended"}});
            return;
        }
        self->viewers_.push_back(viewer);
        self->send_to(viewer, self->simulation_message());
        if (!self->scene_text_.empty()) self->send_to(viewer, {{"type", "SceneState"}, {"value", json::parse(self->scene_text_)}});
        if (self->have_state_) self->send_to(viewer, {{"type", "SimState"}, {"value", net::to_json(self->state_)}});
        if (self->latest_frame_) viewer->send_frame(self->latest_frame_, false);
        self->update_summary();
    });
}

void Simulation::detach(const Viewer* viewer) {
    asio::post(strand_, [self = shared_from_this(), viewer] {
        std::erase_if(self->viewers_, [&](const std::weak_ptr<Viewer>& w) {
            auto v = w.lock();
            return !v || v.get() == viewer;
        });
        std::erase_if(self->requests_, [&](const auto& r) { return r.second.viewer.expired(); });
        self->update_summary();
    });
}

void Simulation::steer(std::shared_ptr<Viewer> viewer, net::Message m) {
    asio::post(strand_, [self = shared_from_this(), viewer, m = std::move(m)] {
        const std::string type = net::message_name(m.id);
        if (self->finished_ || self->name_.empty()) return self->send_to(viewer, error_json(type + ": the simulation is not connected"));
        if (!viewer->may_steer()) return self->send_to(viewer, error_json(type + ": steering needs the token"));
        // A bad scene key is refused here and never reaches the simulation.
        try {
            check_against_scene(self->scene_, m);
        } catch (const net::ProtocolError& e) {
            return self->send_to(viewer, error_json(e.what()));
        }
        if (self->outgoing_bytes_ > kMaxQueuedBytes)
            return self->send_to(viewer, error_json(type + ": the simulation is not keeping up; not sent"));
        if (moves_camera(m)) self->preview_for_camera();
        self->queue(m);
        self->send_to(viewer, {{"type", "Ack"}, {"seq", self->sent_}});
    });
}

void Simulation::request_image(std::shared_ptr<Viewer> viewer, std::string format) {
    asio::post(strand_, [self = shared_from_this(), viewer, format] {
        if (self->finished_ || self->name_.empty()) return self->send_to(viewer, error_json("RequestImage: the simulation is not connected"));
        auto now = std::chrono::steady_clock::now();
        std::erase_if(self->requests_, [&](const auto& r) {
            return r.second.viewer.expired() || now - r.second.at > std::chrono::milliseconds(self->settings_.image_request_timeout_ms);
        });
        for (auto& [id, waiting] : self->requests_)
            if (waiting.viewer.lock() == viewer) return self->send_to(viewer, error_json("RequestImage: an image requested earlier is still on its way"));
        if (self->requests_.size() >= 1024) return self->send_to(viewer, error_json("RequestImage: too many requests waiting"));
        // Watchers together make the cluster render at most watcher_images_per_s extra frames.
        if (!viewer->may_steer() && !self->watcher_images_.take())
            return self->send_to(viewer, error_json("RequestImage: watchers of this simulation asked for too many images; try again in " +
                                                    std::to_string(self->watcher_images_.wait_ms()) + " ms"));
        uint32_t id = self->next_request_++;
        if (self->next_request_ == 0) self->next_request_ = 1;
        self->requests_[id] = {viewer, now};
        self->queue(net::make_image_request({format, id}));
        self->send_to(viewer, {{"type", "Ack"}, {"seq", self->sent_}});
    });
}

void Simulation::set_quality(std::shared_ptr<Viewer> viewer, int quality, bool adaptive) {
    asio::post(strand_, [self = shared_from_this(), viewer, quality, adaptive] {
        if (self->finished_ || self->name_.empty()) return self->send_to(viewer, error_json("Quality: the simulation is not connected"));
        if (!viewer->may_steer()) return self->send_to(viewer, error_json("Quality: steering needs the token"));
        self->quality_ = quality;
        self->adaptive_ = adaptive;
        if (!adaptive) self->previewing_ = false;
        if (!self->previewing_) self->send_stream_settings(false);
        self->send_to(viewer, {{"type", "Ack"}, {"seq", self->sent_}});
    });
}

void Simulation::send_stream_settings(bool preview) {
    net::StreamSettings s;
    s.format = "jpeg";
    s.quality = preview ? std::min(settings_.preview_quality, quality_) : quality_;
    s.scale = preview ? settings_.preview_scale : 1;
    queue(net::make_stream_settings(s));
}

void Simulation::preview_for_camera() {
    if (!adaptive_) return;
    if (!previewing_) {
        previewing_ = true;
        send_stream_settings(true);
    }
    // Re-arming cancels the earlier wait: full quality comes once the camera has rested.
    preview_timer_.expires_after(std::chrono::milliseconds(settings_.preview_hold_ms));
    preview_timer_.async_wait([self = shared_from_this()](boost::system::error_code ec) {
        if (ec || self->finished_ || !self->previewing_) return;
        self->previewing_ = false;
        self->send_stream_settings(false);
    });
}

}  // namespace iris::server
