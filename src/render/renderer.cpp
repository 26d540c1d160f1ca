#include "render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/camera.h"
#include "exec/parallel_for.h"
#include "render/empty_space.h"
#include "render/preintegration.h"
#include "render/range.h"
#include "render/raycast.h"
#include "render/sampler.h"

namespace iris {

namespace {

using Clock = std::chrono::steady_clock;
double milliseconds_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

const char* sampling_name(Sampling s) {
    switch (s) {
        case Sampling::direct: return "direct";
        case Sampling::derived: return "derived";
        case Sampling::texture: return "texture";
        default: return "auto";
    }
}

std::string source_key(const SourceSpec& s, Sampling sampling) {
    return s.name + "|" + s.expression + "|" + (s.interpolation == Interpolation::nearest ? "n" : "t") + "|" +
           sampling_name(sampling);
}

// The derived scalar of every stored cell of a field, x fastest.
void derive_scalar(Backend backend, FieldView f, Expression e, float* out) {
    long long stored = (long long)f.extent.x * f.extent.y * f.extent.z;
    parallel_for(backend, "derive_scalar", stored, [=] IRIS_CPU_GPU(long long cell) {
        int i = int(cell % f.extent.x), j = int((cell / f.extent.x) % f.extent.y),
            k = int(cell / ((long long)f.extent.x * f.extent.y));
        out[cell] = field_value(f, e, f.data_lo.x + i, f.data_lo.y + j, f.data_lo.z + k);
    });
}

// A buffer of at least `count` elements, kept between frames (no allocation per frame).
template <typename T>
Buffer<T>& reuse(Buffer<T>& buffer, size_t count) {
    if (buffer.size() < count) buffer = Buffer<T>(buffer.backend(), count);
    return buffer;
}

// The parameters live in a one-element buffer of the backend: a kernel that took their address in
// parameter space would copy the whole struct to local memory per thread. `MinBlocks` > 0 caps the
// registers so that that many blocks of 128 threads fit on an SM (more warps to hide texture latency,
// at the price of spills); 0 leaves the registers to the compiler.
template <int MinBlocks, bool AlphaOnly, typename Sampler>
void launch_raycast_with(Backend backend, const RenderParams* params, int source_count, const Sampler* samplers,
                         long long threads) {
    Sampler a = samplers[0], b = samplers[1];
    if (source_count == 1) {
        parallel_for_occupancy<MinBlocks>(backend, "raycast", threads, [=] IRIS_CPU_GPU(long long thread) {
            Sampler one[1] = {a};
            render_pixel<Sampler, 1, AlphaOnly>(*params, one, thread);
        });
    } else {
        parallel_for_occupancy<MinBlocks>(backend, "raycast", threads, [=] IRIS_CPU_GPU(long long thread) {
            Sampler pair[2] = {a, b};
            render_pixel<Sampler, 2, AlphaOnly>(*params, pair, thread);
        });
    }
}

template <typename Sampler>
void launch_raycast(Backend backend, int blocks_per_sm, Mode mode, const RenderParams* params, int source_count,
                    const Sampler* samplers, long long threads) {
    bool alpha = mode == Mode::alpha;
    // 8 blocks (64 registers) is offered for the alpha loop alone; iso and mip take 6.
    if (blocks_per_sm == 8 && alpha) {
        launch_raycast_with<8, true>(backend, params, source_count, samplers, threads);
    } else if (blocks_per_sm >= 6) {
        if (alpha) launch_raycast_with<6, true>(backend, params, source_count, samplers, threads);
        else launch_raycast_with<6, false>(backend, params, source_count, samplers, threads);
    } else {
        if (alpha) launch_raycast_with<0, true>(backend, params, source_count, samplers, threads);
        else launch_raycast_with<0, false>(backend, params, source_count, samplers, threads);
    }
}

}  // namespace

// What a source derives from its field. Stale after the data change: its memory is refilled by the
// next prepare of the same source, or freed at the change after that if nothing asked for it.
struct Renderer::Prepared {
    bool current = true;
    Sampling sampling = Sampling::direct;
    FieldView field;
    Expression expression;
    bool nearest = false;
    Buffer<float> dense;  // the derived scalar over the stored cells (derived sampling)
    Texture texture;      // the same in a 3D texture (texture sampling; dense is released)
    BlockLayout layout;
    Buffer<float> touched_min, touched_max, interior_min, interior_max;
    std::pair<float, float> range{0, 0};
    size_t bytes() const {
        return dense.bytes() + texture.bytes() + touched_min.bytes() + touched_max.bytes() + interior_min.bytes() +
               interior_max.bytes();
    }
};

// What a transfer function becomes on the device, kept until it changes.
struct Renderer::Tables {
    Buffer<Vec4> transfer;
    Buffer<Vec4> table;
    Texture table_texture;
    Buffer<int> nonzero_prefix;
};

class TableCache {
public:
    std::map<std::string, std::unique_ptr<Renderer::Tables>> entries;
};

int required_guard(const Scene& scene, const RenderOptions& options) {
    float reach = 0.5f * scene.step * options.preview_factor + 0.5f;
    bool gradients = scene.mode == Mode::iso;
    for (const SourceSpec& s : scene.sources) gradients = gradients || (scene.mode == Mode::alpha && !s.gradient_opacity.empty());
    if (gradients) reach += 0.5f;
    return std::max(1, int(std::ceil(reach)));
}

Renderer::Renderer(Backend backend, std::shared_ptr<TableCache> tables)
    : backend_(backend),
      tables_(tables ? std::move(tables) : std::make_shared<TableCache>()),
      out_rgba_(backend, 0),
      out_depth_(backend, 0),
      out_maximum_(backend, 0),
      block_flags_(backend, 0),
      params_(backend, 0) {}
Renderer::~Renderer() = default;

void Renderer::set_domain(Grid grid, Brick brick) {
    for (int a = 0; a < 3; ++a) {
        if (grid.cells[a] < 1) throw Error("set_domain: grid cells must be positive");
        if (!(grid.spacing[a] > 0) || !std::isfinite(grid.spacing[a]))
            throw Error("set_domain: grid spacing must be positive and finite");
        if (brick.lo[a] < 0 || brick.hi[a] > grid.cells[a] || brick.lo[a] > brick.hi[a])
            throw Error("set_domain: brick lies outside the grid");
    }
    grid_ = grid;
    brick_ = brick;
    prepared_.clear();
}

void Renderer::set_field(const std::string& name, const FieldView& view) {
    if (!view.data) throw Error("field '" + name + "': no data");
    if (view.components != 1 && view.components != 3) throw Error("field '" + name + "': 1 or 3 components");
    for (int a = 0; a < 3; ++a) {
        // The brick plus one cell either side (clamped to the volume) must be stored: samples of the
        // brick's last segments and its trilinear stencils reach that far.
        int need_lo = std::max(brick_.lo[a] - 1, 0), need_hi = std::min(brick_.hi[a] + 1, grid_.cells[a]);
        if (view.data_lo[a] > need_lo || view.data_lo[a] + view.extent[a] < need_hi)
            throw Error("field '" + name + "': stored cells do not cover the brick and one guard layer");
    }
    fields_[name] = view;
    for (auto& [key, p] : prepared_)
        if (key.rfind(name + "|", 0) == 0) p->current = false;
}

void Renderer::data_changed() {
    // What no render asked for since the last change goes; the rest waits to be refilled in place.
    for (auto it = prepared_.begin(); it != prepared_.end();) {
        if (!it->second->current) {
            it = prepared_.erase(it);
        } else {
            it->second->current = false;
            ++it;
        }
    }
}

namespace {
// Rows and slices of a one-component view as a pitched copy reads them, if it is stored that way.
bool pitched_rows(const FieldView& f, long long& row_pitch, long long& slice_rows) {
    if (f.components != 1 || f.stride_x != 1 || f.stride_y < f.extent.x || f.stride_z % f.stride_y != 0) return false;
    row_pitch = f.stride_y;
    slice_rows = f.stride_z / f.stride_y;
    return slice_rows >= f.extent.y;
}

template <class T>
void ensure_size(Buffer<T>& buffer, Backend backend, size_t count) {
    if (buffer.size() != count || buffer.backend() != backend) buffer = Buffer<T>(backend, count);
}

const FieldView& find_field(const std::map<std::string, FieldView>& fields, const SourceSpec& spec, int index) {
    auto field = fields.find(spec.name);
    if (field == fields.end()) {
        std::string known;
        for (auto& f : fields) known += (known.empty() ? "" : ", ") + f.first;
        throw Error("sources[" + std::to_string(index) + "].name: no field '" + spec.name + "' (available: " + known + ")");
    }
    return field->second;
}

Expression source_expression(const SourceSpec& spec, const FieldView& view, int index) {
    std::string key = "sources[" + std::to_string(index) + "].expression";
    Expression expression = parse_expression(spec.expression, key);
    validate_expression(expression, view.components, key);
    return expression;
}

// The sampling a source of `bytes` stored scalars' bytes would get by itself under "auto".
Sampling own_sampling(Backend backend, Mode mode, bool identity, size_t bytes, size_t free_bytes) {
    // The texture is the fastest path (docs/PERFORMANCE.md) but its weights have 8 fractional bits:
    // fine for the integral of alpha mode, too coarse for a maximum or a surface's position.
    if (backend == Backend::cuda && mode == Mode::alpha && free_bytes > bytes * 3) return Sampling::texture;
    if (!identity && free_bytes > bytes * 2) return Sampling::derived;
    return Sampling::direct;
}

// One kernel samples every source the same way: the least capable path any of them gets.
Sampling least_capable(Sampling a, Sampling b) {
    if (a == Sampling::direct || b == Sampling::direct) return Sampling::direct;
    if (a == Sampling::derived || b == Sampling::derived) return Sampling::derived;
    return Sampling::texture;
}
}  // namespace

Renderer::Prepared& Renderer::prepare(const Scene& scene, int index) {
    const SourceSpec& spec = scene.sources[index];
    const FieldView& view = find_field(fields_, spec, index);
    Expression expression = source_expression(spec, view, index);
    const bool identity = view.components == 1 && expression.count == 0;
    long long stored = (long long)view.extent.x * view.extent.y * view.extent.z;
    // Memory of stale entries counts as free: a rebuild reuses it, or frees it when it is short.
    const size_t free_now = memory_info(backend_).first;
    size_t stale_bytes = 0;
    for (auto& entry : prepared_)
        if (!entry.second->current) stale_bytes += entry.second->bytes();
    const size_t free_bytes = free_now + stale_bytes;
    Sampling sampling = scene.sampling;
    if (sampling == Sampling::automatic) {
        // The samplings of all sources are combined before anything is built, so that no source is
        // prepared twice (render_resident only corrects what memory used in between changed).
        sampling = Sampling::texture;
        for (int s = 0; s < int(scene.sources.size()); ++s) {
            const FieldView& f = s == index ? view : find_field(fields_, scene.sources[s], s);
            bool plain = s == index ? identity : f.components == 1 && source_expression(scene.sources[s], f, s).count == 0;
            size_t bytes = size_t(f.extent.x) * f.extent.y * f.extent.z * sizeof(float);
            sampling = least_capable(sampling, own_sampling(backend_, scene.mode, plain, bytes, free_bytes));
        }
    }
    if (sampling == Sampling::texture && backend_ != Backend::cuda)
        throw Error("sampling: 'texture' needs the CUDA backend");

    std::string key = source_key(spec, sampling);
    std::unique_ptr<Prepared> reused;
    if (auto found = prepared_.find(key); found != prepared_.end()) {
        if (found->second->current) return *found->second;
        reused = std::move(found->second);
        prepared_.erase(found);
    }
    // Other stale entries may yet be asked for in this frame (a second source on this field, or
    // this source under the sampling two sources share); they go at the next data change, or now
    // if memory is short for what this entry may allocate (a texture's array and a dense buffer).
    const size_t needed = sampling == Sampling::direct ? 0 : size_t(stored) * sizeof(float) * 2;
    if (free_now < needed)
        for (auto it = prepared_.begin(); it != prepared_.end();) it = it->second->current ? std::next(it) : prepared_.erase(it);

    auto start = Clock::now();
    ++(reused ? pending_.sources_refilled : pending_.sources_prepared);
    std::unique_ptr<Prepared> prepared = reused ? std::move(reused) : std::make_unique<Prepared>();
    Prepared& p = *prepared;
    p.current = true;
    p.sampling = sampling;
    p.field = view;
    p.expression = expression;
    p.nearest = spec.interpolation == Interpolation::nearest;
    // A one-component source as it is stored goes into the texture straight from its cells.
    long long row_pitch = 0, slice_rows = 0;
    const bool straight = sampling == Sampling::texture && identity && pitched_rows(view, row_pitch, slice_rows);
    FieldView ranges_from = p.field;
    Expression ranges_expression = expression;
    if (sampling != Sampling::direct && !straight) {
        ensure_size(p.dense, backend_, size_t(stored));
        derive_scalar(backend_, p.field, expression, p.dense.data());
        ranges_from = scalar_view(p.dense.data(), p.field.data_lo, p.field.extent);
        ranges_expression = Expression{};
        row_pitch = view.extent.x;
        slice_rows = view.extent.y;
    }
    p.layout = block_layout(brick_, kBlockSize);
    size_t blocks = size_t(p.layout.total());
    for (Buffer<float>* b : {&p.touched_min, &p.touched_max, &p.interior_min, &p.interior_max}) ensure_size(*b, backend_, blocks);
    const size_t columns = size_t(block_range_columns(ranges_from, grid_, brick_, p.layout));
    if (block_columns_.size() < columns || block_columns_.backend() != backend_) block_columns_ = Buffer<float>(backend_, columns);
    build_block_ranges(backend_, ranges_from, ranges_expression, grid_, brick_, p.layout, block_columns_.data(), p.touched_min.data(),
                       p.touched_max.data(), p.interior_min.data(), p.interior_max.data());
    std::vector<float> lo(blocks), hi(blocks);
    p.interior_min.download(lo.data(), blocks);
    p.interior_max.download(hi.data(), blocks);
    p.range = {INFINITY, -INFINITY};
    for (size_t b = 0; b < blocks; ++b) {
        p.range.first = std::min(p.range.first, lo[b]);
        p.range.second = std::max(p.range.second, hi[b]);
    }
    // The downloads above waited for the block ranges: what follows is the texture's own time.
    auto textured = Clock::now();
    if (sampling == Sampling::texture) {
        const float* values = straight ? view.data : p.dense.data();
        Int3 e = view.extent;
        if (p.texture.holds(e.x, e.y, e.z, !p.nearest)) {
            p.texture.refill(values, row_pitch, slice_rows);
        } else {
            p.texture = Texture();  // the old array goes before the new one is taken
            p.texture = Texture::volume(values, e.x, e.y, e.z, !p.nearest, row_pitch, slice_rows);
        }
        p.dense = Buffer<float>();  // the texture holds its own copy; the simulation needs the memory more
    }
    synchronize(backend_);
    if (sampling == Sampling::texture) pending_.texture_ms += milliseconds_since(textured);
    pending_.prepare_ms += milliseconds_since(start);
    return *prepared_.emplace(key, std::move(prepared)).first->second;
}

Renderer::Tables& Renderer::tables(const SourceSpec& source, float segment_length, int table_size) {
    std::string key = std::string(backend_name(backend_)) + "|" + source.transfer_function.spec_json + "|" +
                      std::to_string(segment_length) + "|" + std::to_string(table_size);
    auto& entries = tables_->entries;
    auto found = entries.find(key);
    if (found != entries.end()) return *found->second;

    auto start = Clock::now();
    auto made = std::make_unique<Tables>();
    const std::vector<Vec4>& tf = source.transfer_function.table;
    if (tf.size() != size_t(kTransferTableSize)) throw Error("transfer function table has the wrong size");
    made->transfer = Buffer<Vec4>(backend_, tf.size());
    made->transfer.upload(tf.data(), tf.size());
    std::vector<int> prefix(kTransferTableSize + 1, 0);
    for (int i = 0; i < kTransferTableSize; ++i) prefix[i + 1] = prefix[i] + (tf[i].w > 0 ? 1 : 0);
    made->nonzero_prefix = Buffer<int>(backend_, prefix.size());
    made->nonzero_prefix.upload(prefix.data(), prefix.size());
    made->table = Buffer<Vec4>(backend_, size_t(table_size) * table_size);
    build_preintegration_table(backend_, made->transfer.data(), table_size, segment_length, made->table.data());
    synchronize(backend_);
    pending_.tables_ms += milliseconds_since(start);
    return *entries.emplace(key, std::move(made)).first->second;
}

std::pair<float, float> Renderer::local_range(const Scene& scene, int source) {
    return prepare(scene, source).range;
}

template <typename Count>
std::vector<unsigned long long> Renderer::counted(size_t entries, Count count) {
    if (histogram_.size() < entries || histogram_.backend() != backend_) histogram_ = Buffer<unsigned long long>(backend_, entries);
    count(histogram_.data());
    std::vector<unsigned long long> counts(entries);
    histogram_.download(counts.data(), entries);
    return counts;
}

std::vector<unsigned long long> Renderer::key_histogram(const Prepared& prepared, uint32_t prefix, int shift) {
    if (shift < 0 || shift > 24 || shift % 8) throw Error("key histogram: shift must be 0, 8, 16 or 24");
    if (prefix >> (24 - shift)) throw Error("key histogram: the prefix has more bits than the shift leaves");
    return counted(size_t(kKeyBins) + 2, [&](unsigned long long* counts) {
        key_histogram_cells(backend_, prepared.field, prepared.expression, brick_, prefix, shift, counts);
    });
}

std::vector<unsigned long long> Renderer::local_value_histogram(const Scene& scene, int source, float low, float high, int bins) {
    if (bins < 1 || bins > 4096) throw Error("value histogram: bins must be in [1, 4096]");
    if (!(std::isfinite(low) && std::isfinite(high) && low <= high)) throw Error("value histogram: [low, high] must be finite and ordered");
    const Prepared& prepared = prepare(scene, source);
    return counted(size_t(bins), [&](unsigned long long* counts) {
        value_histogram_cells(backend_, prepared.field, prepared.expression, brick_, low, high, bins, counts);
    });
}

std::vector<unsigned long long> Renderer::local_key_histogram(const Scene& scene, int source, uint32_t prefix, int shift) {
    return key_histogram(prepare(scene, source), prefix, shift);
}

std::string Renderer::sampling_used(const Scene& scene, int source) {
    return sampling_name(prepare(scene, source).sampling);
}

ResidentImage Renderer::render_resident(const Scene& scene, const RenderOptions& options) {
    if (scene.sources.empty() || scene.sources.size() > size_t(kMaxSources))
        throw Error("sources: a scene needs one or two sources");
    if (options.preview_factor < 1) throw Error("preview factor must be at least 1");
    if (options.table_size < 2 || options.table_size > 4096) throw Error("table size must be in [2, 4096]");
    if (options.blocks_per_sm != 0 && options.blocks_per_sm != 6 && options.blocks_per_sm != 8)
        throw Error("blocks per SM must be 0, 6 or 8");
    if (scene.clip.planes.size() > size_t(kMaxClipPlanes)) throw Error("clip.planes: at most 8 planes");
    if (!scene.camera_set) throw Error("camera: the scene sets no camera");
    // Transfer functions steered over a long run: drop old tables between frames, never within one.
    if (tables_->entries.size() > 16) tables_->entries.clear();

    int factor = options.preview_factor;
    int width = std::max(1, scene.width / factor), height = std::max(1, scene.height / factor);
    RenderParams p;
    p.camera = make_camera_frame(scene.camera, width, height);
    p.grid = grid_;
    p.brick = brick_;
    Vec3 cells = to_vec3(grid_.cells);
    p.clip_cells = {scene.clip.min * cells, scene.clip.max * cells};
    p.plane_count = int(scene.clip.planes.size());
    for (int i = 0; i < p.plane_count; ++i) {
        p.plane_point[i] = scene.clip.planes[i].point;
        p.plane_normal[i] = normalize(scene.clip.planes[i].normal);
    }
    p.reference_length = min_component(grid_.spacing);
    float step = scene.step * factor;
    p.dt = step * p.reference_length;
    p.mode = scene.mode;
    p.iso_value = scene.iso_value;
    p.termination = options.termination;
    p.source_count = int(scene.sources.size());
    p.skipping = scene.empty_space_skipping;
    p.block_size = kBlockSize;

    // All sources share one sampler type (one kernel): the most capable that every source got.
    Prepared* prepared[kMaxSources] = {nullptr, nullptr};
    Sampling common = Sampling::texture;
    for (int s = 0; s < p.source_count; ++s) {
        prepared[s] = &prepare(scene, s);
        common = least_capable(common, prepared[s]->sampling);
    }
    if (common != prepared[0]->sampling || (p.source_count > 1 && common != prepared[1]->sampling)) {
        Scene forced = scene;
        forced.sampling = common;
        for (int s = 0; s < p.source_count; ++s) prepared[s] = &prepare(forced, s);
    }

    int guard = required_guard(scene, options);
    for (int s = 0; s < p.source_count; ++s) {
        const FieldView& f = prepared[s]->field;
        for (int a = 0; a < 3; ++a) {
            // Within `guard` cells of the volume's faces the samplers clamp to the edge anyway.
            bool short_low = f.data_lo[a] > std::max(brick_.lo[a] - guard, 0);
            bool short_high = f.data_lo[a] + f.extent[a] < std::min(brick_.hi[a] + guard, grid_.cells[a]);
            if (short_low || short_high)
                throw Error("field '" + scene.sources[s].name + "': this scene (" + mode_name(scene.mode) + ", step " +
                            std::to_string(scene.step * options.preview_factor) + ") needs " + std::to_string(guard) +
                            " guard layers at the brick's inner faces");
        }
    }

    Tables* table[kMaxSources] = {nullptr, nullptr};
    for (int s = 0; s < p.source_count; ++s) {
        const SourceSpec& spec = scene.sources[s];
        if (spec.gradient_opacity.size() > size_t(kMaxGradientPoints))
            throw Error("sources[" + std::to_string(s) + "].gradient_opacity: at most 16 points");
        table[s] = &tables(spec, step, options.table_size);
        SourceParams& sp = p.source[s];
        sp.weight = p.source_count == 1 ? 1.0f : (s == 0 ? scene.weight_a : 1.0f - scene.weight_a);
        std::pair<float, float> range{spec.range_min, spec.range_max};
        if (spec.range_mode != RangeMode::fixed) {
            if (options.global_range[s]) {
                range = *options.global_range[s];
            } else {
                // A brick rendered on its own: its own minimum and maximum, or its own percentiles.
                range = prepared[s]->range;
                if (spec.range_mode == RangeMode::percentile) {
                    const Prepared& own = *prepared[s];
                    RangeReduction local;
                    local.min_max = [&](int) { return own.range; };
                    local.histogram = [&](int, uint32_t prefix, int shift) { return key_histogram(own, prefix, shift); };
                    ResolvedRange r = percentile_range(own.range, spec.percentile_low, spec.percentile_high, s, local);
                    range = {r.min, r.max};
                }
            }
        }
        sp.range_min = range.first;
        sp.range_scale = range.second > range.first ? 1.0f / (range.second - range.first) : 0.0f;
        sp.transfer = table[s]->transfer.data();
        sp.table = table[s]->table.data();
        sp.table_size = options.table_size;
        if (common == Sampling::texture) {
            if (!table[s]->table_texture.valid())
                table[s]->table_texture = Texture::table(table[s]->table.data(), options.table_size, options.table_size);
            sp.table_texture = table[s]->table_texture.handle();
        }
        sp.block_min = prepared[s]->touched_min.data();
        sp.block_max = prepared[s]->touched_max.data();
        sp.gradient_points = int(spec.gradient_opacity.size());
        for (int g = 0; g < sp.gradient_points; ++g) {
            sp.gradient_x[g] = spec.gradient_opacity[g][0];
            sp.gradient_y[g] = spec.gradient_opacity[g][1];
        }
    }

    const BlockLayout& layout = prepared[0]->layout;  // every source's blocks share the brick's layout
    p.block_count = layout.count;
    if (p.skipping && p.mode != Mode::mip) {
        Buffer<uint8_t>& flags = reuse(block_flags_, std::max<long long>(layout.total(), 1));
        const int* prefix[kMaxSources] = {table[0]->nonzero_prefix.data(),
                                          p.source_count > 1 ? table[1]->nonzero_prefix.data() : nullptr};
        classify_blocks(backend_, p, prefix, layout.total(), flags.data());
        p.block_empty = flags.data();
    }

    long long pixels = (long long)width * height;
    Buffer<Vec4>& rgba = reuse(out_rgba_, pixels);
    Buffer<float>& depth = reuse(out_depth_, pixels);
    Buffer<float>& maximum = out_maximum_;
    if (p.mode == Mode::mip) p.maximum = reuse(maximum, pixels * 2).data();
    p.rgba = rgba.data();
    p.depth = depth.data();

    Buffer<RenderParams>& params = reuse(params_, 1);
    params.upload(&p, 1);
    synchronize(backend_);
    Stopwatch stopwatch(backend_);
    stopwatch.start();
    if (common == Sampling::texture) {
        TextureSampler samplers[2];
        for (int s = 0; s < p.source_count; ++s)
            samplers[s] = {prepared[s]->texture.handle(), prepared[s]->field.data_lo, prepared[s]->field.extent};
        launch_raycast(backend_, options.blocks_per_sm, p.mode, params.data(), p.source_count, samplers,
                       raycast_threads(width, height));
    } else if (common == Sampling::derived) {
        DenseSampler samplers[2];
        for (int s = 0; s < p.source_count; ++s)
            samplers[s] = {prepared[s]->dense.data(), prepared[s]->field.data_lo, prepared[s]->field.extent,
                           prepared[s]->nearest};
        launch_raycast(backend_, options.blocks_per_sm, p.mode, params.data(), p.source_count, samplers,
                       raycast_threads(width, height));
    } else {
        DirectSampler samplers[2];
        for (int s = 0; s < p.source_count; ++s)
            samplers[s] = {prepared[s]->field, prepared[s]->expression, prepared[s]->nearest};
        launch_raycast(backend_, options.blocks_per_sm, p.mode, params.data(), p.source_count, samplers,
                       raycast_threads(width, height));
    }
    double raycast_ms = stopwatch.stop_ms();
    timings_ = pending_;
    pending_ = RenderTimings{};
    timings_.raycast_ms = raycast_ms;

    ResidentImage out;
    out.backend = backend_;
    out.width = width;
    out.height = height;
    out.mode = p.mode;
    out.depth_source = mip_depth_source(p);
    out.rgba = rgba.data();
    out.depth = depth.data();
    out.maximum = p.mode == Mode::mip ? maximum.data() : nullptr;
    return out;
}

LocalImage Renderer::render(const Scene& scene, const RenderOptions& options) {
    ResidentImage resident = render_resident(scene, options);
    auto start = Clock::now();
    LocalImage image;
    image.width = resident.width;
    image.height = resident.height;
    image.mode = resident.mode;
    image.depth_source = resident.depth_source;
    size_t pixels = size_t(resident.width) * resident.height;
    image.rgba.resize(pixels);
    image.depth.resize(pixels);
    detail::copy(Backend::cpu, image.rgba.data(), backend_, resident.rgba, pixels * sizeof(Vec4));
    detail::copy(Backend::cpu, image.depth.data(), backend_, resident.depth, pixels * sizeof(float));
    if (resident.maximum) {
        image.maximum.resize(pixels * 2);
        detail::copy(Backend::cpu, image.maximum.data(), backend_, resident.maximum, pixels * 2 * sizeof(float));
    }
    timings_.readback_ms = milliseconds_since(start);
    return image;
}

}  // namespace iris
