#include "insitu/visualization.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "composite/compositor.h"
#include "composite/distributed.h"
#include "composite/decomposition.h"
#include "composite/resident.h"
#include "core/error.h"
#include "insitu/encoder.h"
#include "insitu/steering.h"
#include "net/image_codec.h"
#include "net/secret.h"
#include "net/payloads.h"
#include "net/sim_link.h"
#include "render/field.h"
#include "render/finish.h"
#include "render/renderer.h"

namespace iris::insitu {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// The messages rank 0 received, as bytes for one broadcast: (u32 id, u32 length, payload)*.
std::vector<uint8_t> pack(const std::vector<net::SimLink::Received>& received) {
    std::vector<uint8_t> bytes;
    for (const auto& r : received) {
        uint32_t head[2] = {uint32_t(r.message.id), uint32_t(r.message.payload.size())};
        const uint8_t* h = reinterpret_cast<const uint8_t*>(head);
        bytes.insert(bytes.end(), h, h + 8);
        bytes.insert(bytes.end(), r.message.payload.begin(), r.message.payload.end());
    }
    return bytes;
}

std::vector<net::Message> unpack(const std::vector<uint8_t>& bytes) {
    std::vector<net::Message> messages;
    size_t at = 0;
    while (at + 8 <= bytes.size()) {
        uint32_t head[2];
        std::memcpy(head, bytes.data() + at, 8);
        at += 8;
        net::Message m;
        m.id = net::MessageId(head[0]);
        m.payload.assign(bytes.begin() + at, bytes.begin() + at + head[1]);
        at += head[1];
        messages.push_back(std::move(m));
    }
    return messages;
}

// The view a run starts with, per scenario (its headline quantities, as the thesis's figures show
// them): a table of data, the first entry whose sources the simulation offers.
struct FirstView {
    const char* scenario;  // "" matches any
    struct Source {
        const char* name;
        const char* expression;
        const char* transfer_function;
    } a, b;  // b.name null: one source
    float weight_a;
};

// Red-Green (the thesis's scale) over an opacity that is exactly zero for weak values, so that
// empty-space skipping passes over the quiet plasma (the thesis's erf curve never reaches zero).
constexpr const char* kFieldTransfer = R"({"colormap": "red-green", "opacity": {"points": [[0, 0], [0.12, 0], [1, 0.6]]}})";
// |ρ| of all species: zero in the neutral plasma, the wake's exposed ions and compressed electrons
// where it is not; blue to white, its faint values transparent.
constexpr const char* kChargeTransfer =
    R"({"points": [[0, 0.1, 0.3, 0.9], [0.5, 0.4, 0.7, 1], [1, 1, 1, 1]], "opacity": {"points": [[0, 0], [0.08, 0], [0.5, 0.5], [1, 0.9]]}})";
constexpr FirstView kFirstViews[] = {
    {"lwfa", {"E_magnitude", "", kFieldTransfer}, {"charge_density", "abs", kChargeTransfer}, 0.5f},
    {"weibel", {"B_magnitude", "", kFieldTransfer}, {"charge_density", "abs", kChargeTransfer}, 0.7f},
    {"khi", {"B_magnitude", "", kFieldTransfer}, {"charge_density", "abs", kChargeTransfer}, 0.7f},
    {"", {"E_magnitude", "", kFieldTransfer}, {nullptr, nullptr, nullptr}, 1.0f},
};

Scene first_view(const std::string& scenario, const std::vector<std::string>& offered, int width, int height, const Grid& grid) {
    auto has = [&](const char* name) { return name && std::find(offered.begin(), offered.end(), name) != offered.end(); };
    for (const FirstView& v : kFirstViews) {
        if (*v.scenario && scenario != v.scenario) continue;
        if (!has(v.a.name) || (v.b.name && !has(v.b.name))) continue;
        Scene scene = initial_scene(v.a.name, width, height, grid.cells, grid.spacing);
        for (const FirstView::Source* s : {&v.a, &v.b}) {
            if (!s->name) continue;
            if (s == &v.b) scene.sources.emplace_back().name = s->name;
            SourceSpec& spec = scene.sources.back();
            spec.expression = s->expression;
            spec.transfer_function = parse_transfer_function(s->transfer_function, "insitu");
        }
        scene.weight_a = v.weight_a;
        return scene;
    }
    return initial_scene(offered[0], width, height, grid.cells, grid.spacing);
}

// Whether an expression keeps its field's unit (f(k·x) = k·f(x) for k > 0): then a range converts
// to SI by the field's factor.
bool keeps_unit(const std::string& text) {
    Expression e = parse_expression(text, "expression");
    for (int i = 0; i < e.count; ++i)
        if (e.ops[i] != ScalarOp::mul && e.ops[i] != ScalarOp::abs && e.ops[i] != ScalarOp::negate) return false;
    return true;
}

class Visualization final : public sim::Plugin {
public:
    std::string name() const override { return "insitu"; }

    void register_options(sim::OptionRegistry& options) override {
        options.add_integer("insitu.period", "render every N-th step (0: plugin off)", &period_);
        options.add_integer("insitu.start", "first step to render", &start_);
        options.add_text("insitu.serverip", "address of iris-server's simulation port", &server_ip_);
        options.add_integer("insitu.serverport", "iris-server's --sim-port", &server_port_);
        options.add_text("insitu.token", "the secret iris-server prints as sim-token (visible to local users in ps: prefer tokenfile)",
                         &secret_);
        options.add_text("insitu.tokenfile", "a file (mode 0600) holding that secret: iris-server --sim-token-file", &secret_file_);
        options.add_integer("insitu.imagewidth", "frame width in pixels", &width_);
        options.add_integer("insitu.imageheight", "frame height in pixels", &height_);
        options.add_text("insitu.name", "name of this simulation in the server's gallery", &vis_name_);
        options.add_text("insitu.scene", "scene document (JSON) to start with", &scene_file_);
        options.add_text("insitu.compositor", "direct-send, binary-swap, radix-k or auto", &compositor_);
        options.add_text("insitu.wire", "pixels between ranks: float16 (half the bytes; ample for 8-bit frames) or float32",
                         &wire_);
        options.add_integer("insitu.quality", "JPEG quality of streamed frames (1-100)", &quality_);
        options.add_text("insitu.trace", "folder for a per-rank log of the steering messages applied", &trace_dir_);
    }

    bool load(sim::DataConnector& data) override {
        if (period_ <= 0) return false;
        data_ = &data;
        info_ = data.info();
        MPI_Comm_rank(info_.comm, &rank_);
        if (start_ < 0) throw Error("--insitu.start: must be at least 0");
        if (server_port_ < 1 || server_port_ > 65535) throw Error("--insitu.serverport: give the server's --sim-port (1-65535)");
        if (!secret_.empty() && !secret_file_.empty()) throw Error("--insitu.token and --insitu.tokenfile: give one of them");
        if (!secret_file_.empty()) secret_ = net::read_secret_file(secret_file_);  // throws one line naming the file
        if (std::string why = net::secret_problem(secret_); !secret_.empty() && !why.empty()) throw Error("--insitu.token: " + why);
        if (secret_.empty())
            throw Error("--insitu.token or --insitu.tokenfile: the server admits only simulations with its secret (iris-server prints "
                        "it as sim-token, or writes it with --sim-token-file)");
        if (width_ < 16 || width_ > 8192 || height_ < 16 || height_ > 8192)
            throw Error("--insitu.imagewidth/--insitu.imageheight: must be in [16, 8192]");
        if (quality_ < 1 || quality_ > 100) throw Error("--insitu.quality: must be in [1, 100]");
        if (vis_name_.empty()) vis_name_ = info_.scenario.empty() ? "iris-sim" : info_.scenario;
        composite_options_.strategy = parse_strategy(compositor_);
        if (wire_ != "float16" && wire_ != "float32") throw Error("--insitu.wire '" + wire_ + "': expected float16 or float32");
        composite_options_.format = wire_ == "float16" ? PixelFormat::float16 : PixelFormat::float32;

        // The compositor numbers bricks x fastest (composite/decomposition.h); the simulation's ranks
        // may be numbered otherwise, so a communicator ordered by brick is made for the frames.
        decomposition_ = Decomposition{info_.decomposition};
        Int3 c = info_.rank_coords, p = info_.decomposition;
        int brick = c.x + p.x * (c.y + p.y * c.z);
        MPI_Comm_split(info_.comm, 0, brick, &comm_);
        grid_ = Grid{info_.global_cells, info_.cell_size, {0, 0, 0}};
        Brick expected = brick_of(grid_, decomposition_, brick);
        auto same = [](Int3 a, Int3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; };
        int mismatch = !(same(expected.lo, info_.local_lo) && same(expected.hi, info_.local_hi));
        MPI_Allreduce(MPI_IN_PLACE, &mismatch, 1, MPI_INT, MPI_MAX, comm_);
        if (mismatch) throw Error("insitu: the simulation's bricks are not the regular split of its grid the compositor assumes");

        for (const std::string& f : data.field_names()) sources_.push_back(f);
        if (sources_.empty()) throw Error("insitu: the simulation offers no fields");
        state_.scene = first_view(info_.scenario, sources_, int(width_), int(height_), grid_);
        // On CPU cores the first view samples every second smallest cell (a quarter of the default's
        // samples; the lwfa cells are 5 times longer across than along the pulse), so that a laptop
        // keeps pace with the run; steering changes it like any key.
        if (info_.backend == Backend::cpu) state_.scene.step = 2.0f;
        state_.stream.quality = int(quality_);
        if (!scene_file_.empty()) {
            std::ifstream in(scene_file_);
            if (!in) throw Error("--insitu.scene: cannot read '" + scene_file_ + "'");
            std::stringstream text;
            text << in.rdbuf();
            Applied a = apply_message(state_, net::make_json_text(net::MessageId::SceneUpdate, text.str()), sources_);
            if (!a.error.empty()) throw Error("--insitu.scene " + scene_file_ + ": " + a.error);
        }
        renderer_ = std::make_unique<Renderer>(info_.backend);
        renderer_->set_domain(grid_, Brick{info_.local_lo, info_.local_hi});
        resident_ = std::make_unique<ResidentCompositor>(info_.backend);
        if (!trace_dir_.empty()) {
            std::string file = trace_dir_ + "/insitu-trace-" + std::to_string(rank_) + ".txt";
            trace_ = std::fopen(file.c_str(), "w");
            if (!trace_) throw Error("--insitu.trace: cannot write '" + file + "'");
        }
        if (rank_ == 0) {
            net::SimLink::Options o;
            o.host = server_ip_;
            o.port = uint16_t(server_port_);
            o.secret = secret_;
            publish();
            link_ = std::make_unique<net::SimLink>(o, [this] { return introduction(); });
            encoder_ = std::make_unique<FrameEncoder>(*link_);
        }
        return true;
    }

    uint64_t period() const override { return uint64_t(period_); }
    uint64_t start() const override { return uint64_t(start_); }

    void notify(uint64_t step) override {
        data_fresh_ = true;
        data_step_ = step;
        cycle(step, false);
    }

    bool hold(uint64_t step) override {
        // An idle pause naps between polls; after a frame the next cycle comes at once, so that a
        // camera moving continuously gets frames back to back (the nap would cap them at 1/(frame + 5 ms)).
        bool made = cycle(step, true);
        if (state_.paused && !made) std::this_thread::sleep_for(std::chrono::milliseconds(5));
        return state_.paused;
    }

    void unload() override {
        if (rank_ == 0 && link_) {
            finished_ = true;
            publish();
            // The last frames go out before the finished state.
            encoder_->close();
            uint64_t encoded = encoder_->encoded(), skipped = encoder_->dropped();
            double encode_ms = encoder_->encode_ms_total();
            link_->send(net::make_sim_state(sim_state()));
            link_->close(std::chrono::milliseconds(1000));
            if (frames_ > 0)
                std::fprintf(stderr, "insitu: %llu frames, mean ms: render %.2f (slowest rank; preparing new data %.2f, "
                             "of it filling textures %.2f), composite %.2f, on the step %.2f (binding the fields %.2f); "
                             "encode %.2f (own thread, %llu frames)\n",
                             (unsigned long long)frames_, sum_.render_ms / frames_, prepare_ms_sum_ / frames_, texture_ms_sum_ / frames_,
                             sum_.composite_ms / frames_, sum_.total_ms / frames_, bind_ms_sum_ / frames_,
                             encoded ? encode_ms / double(encoded) : 0.0, (unsigned long long)encoded);
            if (skipped || link_->frames_dropped())
                std::fprintf(stderr, "insitu: frames dropped: %llu replaced before encoding, %llu by the link (slow or absent server)\n",
                             (unsigned long long)skipped, (unsigned long long)link_->frames_dropped());
        }
        encoder_.reset();
        link_.reset();
        if (trace_) std::fclose(trace_);
        trace_ = nullptr;
        resident_.reset();
        renderer_.reset();
        if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
    }

private:
    // One cycle: take in the server's messages (all ranks, in order), then render if the data or
    // the view changed since the last frame. Collective. Returns whether it made a frame. From
    // hold(), while running with a frame due at the very next step, a change waits for that frame
    // (one step): steering then never makes a step render twice, whatever the clients send. Paused,
    // or with frames further apart, it renders now.
    bool cycle(uint64_t step, bool may_wait) {
        step_ = step;
        std::vector<uint8_t> bytes;
        if (rank_ == 0) bytes = pack(link_->poll());
        unsigned long long size = bytes.size();
        MPI_Bcast(&size, 1, MPI_UNSIGNED_LONG_LONG, 0, comm_);
        bytes.resize(size_t(size));
        if (size) MPI_Bcast(bytes.data(), int(size), MPI_BYTE, 0, comm_);
        bool scene_changed = false, state_changed = false;
        for (const net::Message& m : unpack(bytes)) {
            Applied a = apply_message(state_, m, sources_);
            if (trace_) trace(m, a);
            scene_changed |= a.scene_changed;
            state_changed |= a.state_changed;
            if (rank_ == 0) {
                if (!a.error.empty()) link_->send(net::make_error(a.error));
                if (a.list_sources)
                    for (const std::string& s : sources_) link_->send(net::make_text(net::MessageId::AvailableDataSource, s));
            }
            if (a.image_requested) view_changed_ = true;
        }
        if (rank_ == 0 && (scene_changed || state_changed)) {
            publish();
            if (scene_changed) link_->send(net::make_json_text(net::MessageId::SceneState, scene_to_json(state_.scene)));
            if (state_changed) link_->send(net::make_sim_state(sim_state()));
        }
        // Paused between two frame steps, the fields in memory are those of the step it holds: they
        // become the frame's data, so that what a paused run shows is the step it says it is at.
        if (state_.paused && step != data_step_) {
            data_fresh_ = true;
            data_step_ = step;
        }
        view_changed_ |= scene_changed;
        stream_due_ |= data_fresh_ || scene_changed;
        const bool next_step_renders = (step + 1) >= uint64_t(start_) && (step + 1 - uint64_t(start_)) % uint64_t(period_) == 0;
        const bool wait = may_wait && !state_.paused && next_step_renders;
        if (!data_fresh_ && !(view_changed_ && !wait)) return false;
        frame();
        return true;
    }

    // Collective: render, composite, and on rank 0 encode and send.
    void frame() {
        auto t0 = Clock::now();
        if (data_fresh_) {
            renderer_->data_changed();
            bound_.clear();
        }
        // A preview (StreamSettings scale > 1, while the camera moves) renders fewer rays at the same
        // sample step, so that the pre-integration tables of the full frame serve it too.
        Scene scene = state_.scene;
        const int scale = std::max(1, state_.stream.scale);
        scene.width = std::max(16, scene.width / scale);
        scene.height = std::max(16, scene.height / scale);
        RenderOptions options;
        // On CPU cores a 128² table (a quarter of the entries, each integrated in half the sub-steps)
        // keeps a transfer-function change interactive; the GPU builds the 256² table in well under a ms.
        if (info_.backend == Backend::cpu) options.table_size = 128;
        std::string problem;
        auto bind_start = Clock::now();
        try {
            for (const SourceSpec& s : scene.sources) bind(s.name);
        } catch (const std::exception& e) {
            problem = e.what();
        }
        const double bind_ms = ms_since(bind_start);
        // Errors while preparing are the same on every rank only when they come from the scene: the
        // flag makes every rank skip the frame together, whatever failed where.
        int failed = !problem.empty();
        MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_MAX, comm_);
        std::vector<net::SourceRange> ranges;
        if (!failed) {
            // Every rank resolves the ranges with the same collectives; a rank whose part fails takes
            // part with nothing and skips the frame below with the others.
            std::vector<ResolvedRange> resolved =
                resolve_ranges(scene, options, mpi_range_reduction(comm_, *renderer_, scene, &problem));
            for (size_t s = 0; s < resolved.size(); ++s) {
                if (!std::isfinite(resolved[s].min) || !std::isfinite(resolved[s].max)) continue;
                ranges.push_back(source_range(scene.sources[s], resolved[s]));
                if (resolved[s].max > resolved[s].min)
                    ranges.back().histogram = shown_histogram(scene, int(s), resolved[s], problem);
            }
        }
        ResidentImage mine;
        if (!failed) {
            try {
                mine = renderer_->render_resident(scene, options);
            } catch (const std::exception& e) {
                problem = e.what();
            }
            failed = !problem.empty();
            MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_MAX, comm_);
        }
        if (failed) {
            // Report once, from rank 0 (or this rank's reason on stderr), and wait for the next change.
            if (!problem.empty()) std::fprintf(stderr, "insitu (rank %d): frame skipped: %s\n", rank_, problem.c_str());
            if (rank_ == 0 && link_) link_->send(net::make_error("frame skipped: " + (problem.empty() ? std::string("a rank failed to render") : problem)));
            data_fresh_ = view_changed_ = stream_due_ = false;
            return;
        }
        // The slowest rank's render (of it, turning a new step's fields into textures and block
        // ranges, and of that the textures alone) and its binding of the fields (the connector
        // deriving its quantities).
        const RenderTimings& rt = renderer_->timings();
        double slowest[4] = {rt.raycast_ms + rt.prepare_ms + rt.tables_ms, rt.prepare_ms, bind_ms, rt.texture_ms};
        MPI_Allreduce(MPI_IN_PLACE, slowest, 4, MPI_DOUBLE, MPI_MAX, comm_);
        const double render_ms = slowest[0];
        auto t1 = Clock::now();
        std::vector<int> order = visibility_order(grid_, decomposition_, make_camera_frame(scene.camera, mine.width, mine.height));
        CompositeStats stats;
        // Alpha and iso frames are finished where each rank's final region lies (on the GPU for
        // CUDA), so that 3 bytes a pixel travel to rank 0; mip is coloured after compositing.
        std::vector<uint8_t> bytes;
        if (scene.mode == Mode::mip) {
            LocalImage image = resident_->composite(comm_, mine, order, composite_options_, &stats);
            if (rank_ == 0) {
                RgbImage rgb = finish_image(image, scene);
                bytes = encoder_->spare();
                bytes.resize(rgb.pixels.size() * 3);
#pragma omp parallel for schedule(static)
                for (size_t i = 0; i < rgb.pixels.size(); ++i) {
                    bytes[3 * i] = to_byte(rgb.pixels[i].x);
                    bytes[3 * i + 1] = to_byte(rgb.pixels[i].y);
                    bytes[3 * i + 2] = to_byte(rgb.pixels[i].z);
                }
            }
        } else {
            bytes = resident_->composite_rgb8(comm_, mine, order, composite_options_, scene.background, &stats,
                                              rank_ == 0 ? encoder_->spare() : std::vector<uint8_t>{});
        }
        double composite_ms = ms_since(t1);
        const bool stream = stream_due_;
        data_fresh_ = view_changed_ = stream_due_ = false;
        if (rank_ != 0) return;
        if (data_step_ != last_step_sent_) {
            link_->send(net::make_time_step(data_step_));
            last_step_sent_ = data_step_;
        }
        // A preview goes out at its own size; clients scale it.
        if (state_.png_writer) write_png(mine.width, mine.height, bytes);

        FrameEncoder::Frame f;
        f.requested = state_.image_request != 0;
        f.started = t0;
        net::ImageHeader& h = f.header;
        h.step = data_step_;
        h.time_s = data_->time();
        h.width = uint32_t(mine.width);
        h.height = uint32_t(mine.height);
        h.format = f.requested ? state_.image_request_format : state_.stream.format;
        h.quality = state_.stream.quality;
        h.scale = scale;
        h.applied = link_->applied();
        h.request = state_.image_request;
        h.timings = {render_ms, composite_ms, 0, 0};
        h.dropped = link_->frames_dropped();
        h.ranges = std::move(ranges);
        f.rgb = std::move(bytes);
        if (f.requested && stream) {
            // A requested image goes to its requester only: the stream gets this picture too, in its
            // own format, or clients that keep requesting images would starve everybody else's stream.
            FrameEncoder::Frame streamed = f;
            streamed.requested = false;
            streamed.header.format = state_.stream.format;
            streamed.header.request = 0;
            encoder_->submit(std::move(streamed));
        }
        ++frames_;
        sum_.render_ms += render_ms;
        prepare_ms_sum_ += slowest[1];
        bind_ms_sum_ += slowest[2];
        texture_ms_sum_ += slowest[3];
        sum_.composite_ms += composite_ms;
        sum_.total_ms += ms_since(t0);  // what the simulation waited for
        encoder_->submit(std::move(f));
        state_.image_request = 0;
    }

    // The field `name` of the current step as a renderer source, where the simulation keeps it: E, B
    // and J in place, a derived quantity in memory of its own until the next step (sim/plugin.h),
    // so that nothing is copied out.
    void bind(const std::string& name) {
        if (bound_.count(name)) return;
        sim::FieldRef f = data_->field(name);
        FieldView view;
        view.data = f.data;
        view.data_lo = f.data_lo;
        view.extent = f.extent;
        view.stride_x = f.stride_x;
        view.stride_y = f.stride_y;
        view.stride_z = f.stride_z;
        view.components = f.components;
        view.component_stride = f.component_stride;
        renderer_->set_field(name, view);
        bound_.insert(name);
        units_[name] = {f.unit_si, f.unit};
    }

    // The cells of all ranks within a source's range, in the bins the transfer-function editor shows
    // under its curve (collective: every rank calls it for the same sources).
    std::vector<uint64_t> shown_histogram(const Scene& scene, int source, const ResolvedRange& range, std::string& problem) {
        std::vector<unsigned long long> counts(size_t(kShownHistogramBins), 0);
        try {
            counts = renderer_->local_value_histogram(scene, source, range.min, range.max, kShownHistogramBins);
        } catch (const std::exception& e) {
            if (problem.empty()) problem = e.what();
        }
        MPI_Allreduce(MPI_IN_PLACE, counts.data(), int(counts.size()), MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm_);
        return {counts.begin(), counts.end()};
    }

    // The range a source was normalised with, in SI where its expression keeps the unit.
    net::SourceRange source_range(const SourceSpec& spec, const ResolvedRange& resolved) const {
        net::SourceRange r;
        r.source = spec.name;
        r.min = resolved.min;
        r.max = resolved.max;
        r.mode = resolved.mode;
        auto unit = units_.find(spec.name);
        if (unit != units_.end() && !unit->second.second.empty() && keeps_unit(spec.expression)) {
            r.unit_si = unit->second.first;
            r.min = resolved.min * r.unit_si;
            r.max = resolved.max * r.unit_si;
            r.unit = unit->second.second;
        }
        return r;
    }

    // One line per message applied on this rank: its number, name, payload checksum and outcome,
    // so that tests can check that every rank took the same messages in the same order.
    void trace(const net::Message& m, const Applied& a) {
        uint64_t hash = 1469598103934665603ull;  // FNV-1a
        for (uint8_t b : m.payload) hash = (hash ^ b) * 1099511628211ull;
        std::fprintf(trace_, "%llu %s %zu %016llx %s\n", (unsigned long long)++traced_, net::message_name(m.id).c_str(),
                     m.payload.size(), (unsigned long long)hash, a.error.empty() ? "ok" : "refused");
        std::fflush(trace_);
    }

    void write_png(int w, int h, const std::vector<uint8_t>& rgb) {
        char file[512];
        std::snprintf(file, sizeof file, "%s/insitu_%s_%06llu.png", info_.output_dir.c_str(), vis_name_.c_str(),
                      (unsigned long long)step_);
        std::vector<uint8_t> png = net::encode_png(rgb.data(), w, h, 6);
        std::ofstream out(file, std::ios::binary);
        out.write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
        out.close();
        // The clients that turned the writer on hear of a failure (once, until a frame is written
        // again); the run goes on.
        if (!out) {
            if (!png_failing_) {
                std::string line = std::string("PNG writer: cannot write ") + file + ": " + std::strerror(errno);
                std::fprintf(stderr, "insitu: %s\n", line.c_str());
                link_->send(net::make_error(line));
            }
            png_failing_ = true;
        } else {
            png_failing_ = false;
        }
    }

    net::SimState sim_state() const {
        net::SimState s;
        s.paused = state_.paused;
        s.png_writer = state_.png_writer;
        s.step = step_;
        s.finished = finished_;
        return s;
    }

    // What the link's thread sends after each connect, from a copy guarded by its own mutex.
    void publish() {
        std::lock_guard<std::mutex> lock(published_mutex_);
        published_scene_ = scene_to_json(state_.scene);
        published_state_ = sim_state();
        Vec3 lo = to_vec3(info_.window_offset) * info_.cell_size;
        Vec3 hi = lo + to_vec3(info_.global_cells) * info_.cell_size;
        published_area_ = {lo.x, lo.y, lo.z, hi.x, hi.y, hi.z};
    }

    std::vector<net::Message> introduction() {
        std::lock_guard<std::mutex> lock(published_mutex_);
        std::vector<net::Message> m;
        m.push_back(net::make_text(net::MessageId::VisName, vis_name_));
        m.push_back(net::make_image_size({uint32_t(width_), uint32_t(height_)}));
        for (const std::string& s : sources_) m.push_back(net::make_text(net::MessageId::AvailableDataSource, s));
        m.push_back(net::make_box(net::MessageId::VisibleSimulationArea, published_area_));
        m.push_back(net::make_json_text(net::MessageId::SceneState, published_scene_));
        m.push_back(net::make_sim_state(published_state_));
        return m;
    }

    // Options.
    long long period_ = 0, start_ = 0, server_port_ = 0, width_ = 1024, height_ = 768, quality_ = 85;
    std::string server_ip_ = "127.0.0.1", vis_name_, scene_file_, compositor_ = "auto", trace_dir_, wire_ = "float16";
    std::string secret_, secret_file_;  // the simulation secret (Authenticate)
    std::FILE* trace_ = nullptr;
    unsigned long long traced_ = 0;

    sim::DataConnector* data_ = nullptr;
    sim::SimulationInfo info_;
    MPI_Comm comm_ = MPI_COMM_NULL;
    int rank_ = 0;
    Grid grid_;
    Decomposition decomposition_;
    CompositeOptions composite_options_;
    std::vector<std::string> sources_;
    ViewState state_;
    std::unique_ptr<Renderer> renderer_;
    std::unique_ptr<ResidentCompositor> resident_;
    std::set<std::string> bound_;  // fields handed to the renderer for this step
    std::map<std::string, std::pair<double, std::string>> units_;  // a bound field's SI factor and unit
    std::unique_ptr<net::SimLink> link_;
    std::unique_ptr<FrameEncoder> encoder_;  // rank 0; before link_ in teardown
    uint64_t step_ = 0, data_step_ = 0, last_step_sent_ = ~uint64_t(0);
    bool data_fresh_ = false, view_changed_ = false, finished_ = false;
    bool stream_due_ = false;  // the stream has not had a frame of the current data and scene
    bool png_failing_ = false;  // the PNG writer's last file could not be written (the clients were told)
    unsigned long long frames_ = 0;
    net::FrameTimings sum_;  // over all frames, for the summary at the end
    double prepare_ms_sum_ = 0, bind_ms_sum_ = 0, texture_ms_sum_ = 0;

    std::mutex published_mutex_;
    std::string published_scene_;
    net::SimState published_state_;
    net::Box published_area_{};
};

}  // namespace

std::unique_ptr<sim::Plugin> make_visualization_plugin() { return std::make_unique<Visualization>(); }

}  // namespace iris::insitu
