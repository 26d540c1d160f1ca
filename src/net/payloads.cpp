#include "net/payloads.h"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cctype>
#include <cstring>

#include "core/scene.h"
#include "net/image_codec.h"
#include "net/secret.h"

namespace iris::net {

static_assert(std::endian::native == std::endian::little, "the wire format is little-endian; add byte swaps here");

using json = nlohmann::json;

namespace {

[[noreturn]] void fail(MessageId id, const std::string& why) { throw ProtocolError(message_name(id) + ": " + why); }

void expect(const Message& m, std::initializer_list<MessageId> ids) {
    if (std::find(ids.begin(), ids.end(), m.id) == ids.end())
        throw ProtocolError(message_name(m.id) + ": not a message this decoder reads");
}

void expect_size(const Message& m, size_t size) {
    if (m.payload.size() != size)
        fail(m.id, "payload is " + std::to_string(m.payload.size()) + " bytes, expected " + std::to_string(size));
}

template <class T>
void put(std::vector<uint8_t>& out, T v) {
    uint8_t bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof(T));
    out.insert(out.end(), bytes, bytes + sizeof(T));
}

template <class T>
T get(const std::vector<uint8_t>& payload, size_t offset) {
    T v;
    std::memcpy(&v, payload.data() + offset, sizeof(T));
    return v;
}

float finite_at(const Message& m, size_t index) {
    float v = get<float>(m.payload, 4 * index);
    if (!std::isfinite(v)) fail(m.id, "value " + std::to_string(index) + " is not a finite number");
    return v;
}

float unit_at(const Message& m, size_t index) {
    float v = finite_at(m, index);
    if (v < 0 || v > 1) fail(m.id, "value " + std::to_string(index) + " is outside [0, 1]");
    return v;
}

Message with_payload(MessageId id, std::vector<uint8_t> payload) {
    Message m;
    m.id = id;
    m.payload = std::move(payload);
    return m;
}

// Deepest nesting of arrays and objects, counted outside strings, so that a hostile document
// cannot exhaust the stack of a recursive walk later.
bool nesting_within(std::string_view text, int limit) {
    int depth = 0;
    bool in_string = false, escaped = false;
    for (char c : text) {
        if (in_string) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            if (++depth > limit) return false;
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return true;
}

bool is_u64(const json& j) { return j.is_number_unsigned() || (j.is_number_integer() && j.get<int64_t>() >= 0); }

uint64_t u64_key(const json& j, const char* key, const std::string& what) {
    if (!j.contains(key)) throw ProtocolError(what + ": \"" + key + "\" is missing");
    if (!is_u64(j[key])) throw ProtocolError(what + ": \"" + key + "\" must be a non-negative integer");
    return j[key].get<uint64_t>();
}

int int_in(const json& j, const char* key, int lo, int hi, const std::string& what) {
    uint64_t v = u64_key(j, key, what);
    if (v < uint64_t(lo) || v > uint64_t(hi))
        throw ProtocolError(what + ": \"" + key + "\" must be in " + std::to_string(lo) + "…" + std::to_string(hi));
    return int(v);
}

bool bool_key(const json& j, const char* key, const std::string& what) {
    if (!j.contains(key)) throw ProtocolError(what + ": \"" + key + "\" is missing");
    if (!j[key].is_boolean()) throw ProtocolError(what + ": \"" + key + "\" must be true or false");
    return j[key].get<bool>();
}

double finite_key(const json& j, const char* key, const std::string& what) {
    if (!j[key].is_number() || !std::isfinite(j[key].get<double>()))
        throw ProtocolError(what + ": \"" + key + "\" must be a finite number");
    return j[key].get<double>();
}

std::string format_key(const json& j, const std::string& what) {
    if (!j.contains("format")) throw ProtocolError(what + ": \"format\" is missing");
    if (!j["format"].is_string() || (j["format"] != "jpeg" && j["format"] != "png"))
        throw ProtocolError(what + ": \"format\" must be \"jpeg\" or \"png\"");
    return j["format"].get<std::string>();
}

void only_keys(const json& j, std::initializer_list<const char*> keys, const std::string& what) {
    if (!j.is_object()) throw ProtocolError(what + ": must be a JSON object");
    for (auto it = j.begin(); it != j.end(); ++it)
        if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return it.key() == k; }))
            throw ProtocolError(what + ": unknown key \"" + it.key() + "\"");
}

}  // namespace

json parse_json_object(std::string_view text, const std::string& what) {
    if (!nesting_within(text, 64)) throw ProtocolError(what + ": JSON nested deeper than 64 levels");
    json j = json::parse(text.begin(), text.end(), nullptr, false);
    if (j.is_discarded()) throw ProtocolError(what + ": not valid JSON");
    if (!j.is_object()) throw ProtocolError(what + ": must be a JSON object");
    return j;
}

// --- encoders -----------------------------------------------------------------------------------

Message make_empty(MessageId id) { return with_payload(id, {}); }

Message make_image_size(ImageSize size) {
    std::vector<uint8_t> p;
    put(p, size.width);
    put(p, size.height);
    return with_payload(MessageId::ImageSize, std::move(p));
}

Message make_time_step(uint64_t step) {
    std::vector<uint8_t> p;
    put(p, step);
    return with_payload(MessageId::TimeStep, std::move(p));
}

Message make_text(MessageId id, std::string_view text) { return with_payload(id, std::vector<uint8_t>(text.begin(), text.end())); }

Message make_error(std::string_view line) {
    std::string text = one_line(line);
    if (text.empty()) text = "error";
    return make_text(MessageId::Error, text);
}

Message make_vec3(MessageId id, Vec3 v) {
    std::vector<uint8_t> p;
    put(p, v.x);
    put(p, v.y);
    put(p, v.z);
    return with_payload(id, std::move(p));
}

Message make_scalar(MessageId id, float v) {
    std::vector<uint8_t> p;
    put(p, v);
    return with_payload(id, std::move(p));
}

Message make_box(MessageId id, const Box& box) {
    std::vector<uint8_t> p;
    for (float v : box) put(p, v);
    return with_payload(id, std::move(p));
}

Message make_table(MessageId id, const Table& table) {
    std::vector<uint8_t> p;
    p.reserve(table.size() * 16);
    for (const Rgba& e : table)
        for (float v : e) put(p, v);
    return with_payload(id, std::move(p));
}

Message make_count(uint32_t count) {
    std::vector<uint8_t> p;
    put(p, count);
    return with_payload(MessageId::VisListLength, std::move(p));
}

Message make_json_text(MessageId id, std::string_view json_text) { return make_text(id, json_text); }

Message make_authenticate(const Authentication& a) {
    std::vector<uint8_t> p;
    put(p, a.run);
    p.insert(p.end(), a.secret.begin(), a.secret.end());
    return with_payload(MessageId::Authenticate, std::move(p));
}
Message make_json(MessageId id, const json& doc) { return make_text(id, doc.dump()); }

json to_json(const SimState& s) {
    return {{"paused", s.paused}, {"png_writer", s.png_writer}, {"step", s.step}, {"finished", s.finished}};
}
json to_json(const StreamSettings& s) { return {{"format", s.format}, {"quality", s.quality}, {"scale", s.scale}}; }

json ranges_to_json(const std::vector<SourceRange>& ranges) {
    json a = json::array();
    for (const SourceRange& r : ranges) {
        a.push_back({{"source", r.source},
                     {"min", r.min},
                     {"max", r.max},
                     {"unit", r.unit},
                     {"mode", range_mode_name(r.mode)},
                     {"unit_si", r.unit_si}});
        if (!r.histogram.empty()) a.back()["histogram"] = r.histogram;
    }
    return a;
}

json to_json(const ImageHeader& h) {
    return {{"step", h.step},
            {"time_s", h.time_s},
            {"width", h.width},
            {"height", h.height},
            {"format", h.format},
            {"quality", h.quality},
            {"scale", h.scale},
            {"applied", h.applied},
            {"request", h.request},
            {"timings",
             {{"render_ms", h.timings.render_ms},
              {"composite_ms", h.timings.composite_ms},
              {"encode_ms", h.timings.encode_ms},
              {"total_ms", h.timings.total_ms}}},
            {"bytes", h.bytes},
            {"dropped", h.dropped},
            {"ranges", ranges_to_json(h.ranges)}};
}

Message make_sim_state(const SimState& state) { return make_json(MessageId::SimState, to_json(state)); }
Message make_stream_settings(const StreamSettings& s) { return make_json(MessageId::StreamSettings, to_json(s)); }
Message make_image_request(const ImageRequest& r) {
    return make_json(MessageId::RequestImage, json{{"format", r.format}, {"request", r.request}});
}

Message make_image(const json& header, std::span<const uint8_t> encoded) {
    std::string text = header.dump();
    std::vector<uint8_t> p;
    p.reserve(4 + text.size() + encoded.size());
    put(p, uint32_t(text.size()));
    p.insert(p.end(), text.begin(), text.end());
    p.insert(p.end(), encoded.begin(), encoded.end());
    return with_payload(MessageId::Image, std::move(p));
}

Message make_image(const ImageHeader& header, std::span<const uint8_t> encoded) {
    ImageHeader h = header;
    h.bytes = encoded.size();
    return make_image(to_json(h), encoded);
}

// --- decoders -----------------------------------------------------------------------------------

ImageSize decode_image_size(const Message& m) {
    expect(m, {MessageId::ImageSize});
    expect_size(m, 8);
    ImageSize s{get<uint32_t>(m.payload, 0), get<uint32_t>(m.payload, 4)};
    if (s.width < 1 || s.width > kMaxImageSide || s.height < 1 || s.height > kMaxImageSide)
        fail(m.id, std::to_string(s.width) + "x" + std::to_string(s.height) + " is outside 1…" + std::to_string(kMaxImageSide));
    return s;
}

uint64_t decode_time_step(const Message& m) {
    expect(m, {MessageId::TimeStep});
    expect_size(m, 8);
    return get<uint64_t>(m.payload, 0);
}

std::string decode_text(const Message& m) {
    expect(m, {MessageId::VisName, MessageId::AvailableDataSource, MessageId::DataSourceA, MessageId::DataSourceB,
               MessageId::VisRivURI, MessageId::Error});
    if (m.payload.size() > kMaxStringBytes)
        fail(m.id, "text of " + std::to_string(m.payload.size()) + " bytes is over the limit of " + std::to_string(kMaxStringBytes));
    std::string text(m.payload.begin(), m.payload.end());
    if (text.find('\0') != std::string::npos) fail(m.id, "text contains a NUL byte");
    if (!is_utf8(text)) fail(m.id, "text is not valid UTF-8");
    if (m.id == MessageId::VisName) {
        if (text.empty() || text.size() > kMaxNameBytes) fail(m.id, "name must be 1…128 bytes");
        for (char c : text)
            if (!(std::isalnum(uint8_t(c)) || c == '.' || c == '_' || c == '-'))
                fail(m.id, "name may hold only A-Z a-z 0-9 . _ -");
    } else if (m.id == MessageId::AvailableDataSource || m.id == MessageId::DataSourceA || m.id == MessageId::DataSourceB) {
        if (text.empty() && m.id != MessageId::DataSourceB) fail(m.id, "source name is empty");
        if (text.size() > kMaxSourceBytes) fail(m.id, "a source name is at most " + std::to_string(kMaxSourceBytes) + " bytes");
    }
    return text;
}

Vec3 decode_vec3(const Message& m) {
    expect(m, {MessageId::CameraPosition, MessageId::CameraFocalPoint, MessageId::BackgroundColor});
    expect_size(m, 12);
    if (m.id == MessageId::BackgroundColor) return {unit_at(m, 0), unit_at(m, 1), unit_at(m, 2)};
    return {finite_at(m, 0), finite_at(m, 1), finite_at(m, 2)};
}

float decode_scalar(const Message& m) {
    expect(m, {MessageId::Weighting, MessageId::IsoSurfaceValue});
    expect_size(m, 4);
    return unit_at(m, 0);
}

Box decode_box(const Message& m) {
    expect(m, {MessageId::Clipping, MessageId::VisibleSimulationArea});
    expect_size(m, 24);
    Box b;
    for (size_t i = 0; i < 6; ++i) b[i] = m.id == MessageId::Clipping ? unit_at(m, i) : finite_at(m, i);
    for (int a = 0; a < 3; ++a)
        if (b[a] > b[a + 3]) fail(m.id, "min is greater than max along axis " + std::string(1, "xyz"[a]));
    return b;
}

Table decode_table(const Message& m) {
    expect(m, {MessageId::TransferFunctionA, MessageId::TransferFunctionB});
    if (m.payload.size() % 16 != 0) fail(m.id, "payload of " + std::to_string(m.payload.size()) + " bytes is not a whole number of RGBA entries");
    size_t n = m.payload.size() / 16;
    if (n < kMinTableEntries || n > kMaxTableEntries) fail(m.id, std::to_string(n) + " entries, expected 2…4096");
    Table t(n);
    for (size_t i = 0; i < n; ++i)
        for (size_t c = 0; c < 4; ++c) t[i][c] = unit_at(m, 4 * i + c);
    return t;
}

Authentication decode_authenticate(const Message& m) {
    expect(m, {MessageId::Authenticate});
    if (m.payload.size() < 9 || m.payload.size() > 8 + kMaxSecretBytes)
        fail(m.id, "payload must be a u64 run and a secret of 1…" + std::to_string(kMaxSecretBytes) + " bytes");
    Authentication a;
    a.run = get<uint64_t>(m.payload, 0);
    a.secret.assign(m.payload.begin() + 8, m.payload.end());
    // Never quoted: an error line goes to logs and back to the peer.
    if (std::string why = secret_problem(a.secret); !why.empty()) fail(m.id, "the secret " + why);
    return a;
}

uint32_t decode_count(const Message& m) {
    expect(m, {MessageId::VisListLength});
    expect_size(m, 4);
    return get<uint32_t>(m.payload, 0);
}

json decode_json(const Message& m) {
    expect(m, {MessageId::SceneUpdate, MessageId::SceneState, MessageId::SimState, MessageId::StreamSettings,
               MessageId::RequestImage});
    std::string_view text(reinterpret_cast<const char*>(m.payload.data()), m.payload.size());
    return parse_json_object(text, message_name(m.id));
}

SimState sim_state_from_json(const json& j) {
    const std::string what = "SimState";
    only_keys(j, {"paused", "png_writer", "step", "finished"}, what);
    SimState s;
    s.paused = bool_key(j, "paused", what);
    s.png_writer = bool_key(j, "png_writer", what);
    s.step = u64_key(j, "step", what);
    s.finished = bool_key(j, "finished", what);
    return s;
}

StreamSettings stream_settings_from_json(const json& j) {
    const std::string what = "StreamSettings";
    only_keys(j, {"format", "quality", "scale"}, what);
    StreamSettings s;
    s.format = format_key(j, what);
    s.quality = int_in(j, "quality", 1, 100, what);
    s.scale = int_in(j, "scale", 1, 4, what);
    if (s.scale == 3) throw ProtocolError(what + ": \"scale\" must be 1, 2 or 4");
    return s;
}

ImageRequest image_request_from_json(const json& j) {
    const std::string what = "RequestImage";
    only_keys(j, {"format", "request"}, what);
    ImageRequest r;
    r.format = format_key(j, what);
    uint64_t request = u64_key(j, "request", what);
    if (request > UINT32_MAX) throw ProtocolError(what + ": \"request\" must fit 32 bits");
    r.request = uint32_t(request);
    return r;
}

ImageHeader image_header_from_json(const json& j) {
    const std::string what = "Image header";
    only_keys(j, {"step", "time_s", "width", "height", "format", "quality", "scale", "applied", "request", "timings",
                  "bytes", "dropped", "fps", "ranges"},
              what);
    ImageHeader h;
    h.step = u64_key(j, "step", what);
    h.width = uint32_t(int_in(j, "width", 1, int(kMaxImageSide), what));
    h.height = uint32_t(int_in(j, "height", 1, int(kMaxImageSide), what));
    h.format = format_key(j, what);
    h.bytes = u64_key(j, "bytes", what);
    if (j.contains("time_s")) h.time_s = finite_key(j, "time_s", what);
    if (j.contains("quality")) h.quality = int_in(j, "quality", 1, 100, what);
    if (j.contains("scale")) {
        h.scale = int_in(j, "scale", 1, 4, what);
        if (h.scale == 3) throw ProtocolError(what + ": \"scale\" must be 1, 2 or 4");
    }
    if (j.contains("applied")) h.applied = u64_key(j, "applied", what);
    if (j.contains("request")) {
        uint64_t r = u64_key(j, "request", what);
        if (r > UINT32_MAX) throw ProtocolError(what + ": \"request\" must fit 32 bits");
        h.request = uint32_t(r);
    }
    if (j.contains("dropped")) h.dropped = u64_key(j, "dropped", what);
    if (j.contains("fps")) finite_key(j, "fps", what);
    if (j.contains("ranges")) {
        const json& a = j["ranges"];
        const std::string rw = what + " ranges";
        if (!a.is_array() || a.size() > 2) throw ProtocolError(rw + ": must be an array of at most 2 sources");
        for (const json& r : a) {
            only_keys(r, {"source", "min", "max", "unit", "mode", "unit_si", "histogram"}, rw);
            SourceRange range;
            if (!r.contains("source") || !r["source"].is_string() || r["source"].get<std::string>().empty() ||
                r["source"].get<std::string>().size() > kMaxNameBytes)
                throw ProtocolError(rw + ": \"source\" must be a name of 1 to " + std::to_string(kMaxNameBytes) + " bytes");
            range.source = r["source"].get<std::string>();
            if (!r.contains("min") || !r.contains("max")) throw ProtocolError(rw + ": \"min\" and \"max\" are required");
            range.min = finite_key(r, "min", rw);
            range.max = finite_key(r, "max", rw);
            if (range.min > range.max) throw ProtocolError(rw + ": \"min\" is above \"max\"");
            if (r.contains("unit")) {
                if (!r["unit"].is_string() || r["unit"].get<std::string>().size() > kMaxUnitBytes)
                    throw ProtocolError(rw + ": \"unit\" must be a string of at most " + std::to_string(kMaxUnitBytes) + " bytes");
                range.unit = r["unit"].get<std::string>();
            }
            if (r.contains("mode")) {
                const json& m = r["mode"];
                const std::string name = m.is_string() ? m.get<std::string>() : "";
                bool known = false;
                for (RangeMode mode : {RangeMode::automatic, RangeMode::percentile, RangeMode::fixed})
                    if (name == range_mode_name(mode)) {
                        range.mode = mode;
                        known = true;
                    }
                if (!known) throw ProtocolError(rw + ": \"mode\" must be \"auto\", \"percentile\" or \"fixed\"");
            }
            if (r.contains("unit_si")) {
                range.unit_si = finite_key(r, "unit_si", rw);
                if (!(range.unit_si > 0)) throw ProtocolError(rw + ": \"unit_si\" must be positive");
            }
            if (r.contains("histogram")) {
                const json& bins = r["histogram"];
                if (!bins.is_array() || bins.size() > kMaxHistogramBins)
                    throw ProtocolError(rw + ": \"histogram\" must be an array of at most " + std::to_string(kMaxHistogramBins) + " counts");
                for (const json& count : bins) {
                    if (!count.is_number_unsigned() && !(count.is_number_integer() && count.get<int64_t>() >= 0))
                        throw ProtocolError(rw + ": \"histogram\" must hold non-negative integers");
                    range.histogram.push_back(count.get<uint64_t>());
                }
            }
            h.ranges.push_back(std::move(range));
        }
    }
    if (j.contains("timings")) {
        const json& t = j["timings"];
        const std::string tw = what + " timings";
        only_keys(t, {"render_ms", "composite_ms", "encode_ms", "total_ms"}, tw);
        double* fields[] = {&h.timings.render_ms, &h.timings.composite_ms, &h.timings.encode_ms, &h.timings.total_ms};
        const char* names[] = {"render_ms", "composite_ms", "encode_ms", "total_ms"};
        for (int i = 0; i < 4; ++i)
            if (t.contains(names[i])) {
                *fields[i] = finite_key(t, names[i], tw);
                if (*fields[i] < 0) throw ProtocolError(tw + ": \"" + names[i] + "\" must not be negative");
            }
    }
    return h;
}

SimState decode_sim_state(const Message& m) {
    expect(m, {MessageId::SimState});
    return sim_state_from_json(decode_json(m));
}

StreamSettings decode_stream_settings(const Message& m) {
    expect(m, {MessageId::StreamSettings});
    return stream_settings_from_json(decode_json(m));
}

ImageRequest decode_image_request(const Message& m) {
    expect(m, {MessageId::RequestImage});
    return image_request_from_json(decode_json(m));
}

ImageView decode_image(const Message& m) {
    expect(m, {MessageId::Image});
    if (m.payload.size() < 4) fail(m.id, "payload is shorter than its header length");
    uint32_t header_length = get<uint32_t>(m.payload, 0);
    if (header_length > kMaxPayload || header_length > m.payload.size() - 4)
        fail(m.id, "header length " + std::to_string(header_length) + " runs past the payload");
    std::string_view text(reinterpret_cast<const char*>(m.payload.data()) + 4, header_length);
    ImageView view;
    view.header_json = parse_json_object(text, "Image header");
    view.header = image_header_from_json(view.header_json);
    view.bytes = std::span<const uint8_t>(m.payload).subspan(4 + header_length);
    if (view.header.bytes != view.bytes.size())
        fail(m.id, "header says " + std::to_string(view.header.bytes) + " bytes, the image has " + std::to_string(view.bytes.size()));
    // The structure of the file, its size that of the header (see encoded_image_problem).
    if (std::string problem = encoded_image_problem(view.bytes, view.header.format, view.header.width, view.header.height);
        !problem.empty())
        fail(m.id, problem);
    return view;
}

void validate(const Message& m, Sender from) {
    using M = MessageId;
    if (!is_known(uint32_t(m.id))) throw ProtocolError(message_name(m.id) + ": unknown message");
    if (!may_send(from, m.id))
        throw ProtocolError(message_name(m.id) + ": not a message the " +
                            (from == Sender::simulation ? "simulation" : "server") + " may send");
    if (m.payload.size() > payload_limit(uint32_t(m.id))) fail(m.id, "payload over the size limit");
    switch (m.id) {
    case M::Image: decode_image(m); break;
    case M::ImageSize: decode_image_size(m); break;
    case M::TimeStep: decode_time_step(m); break;
    case M::VisName:
    case M::AvailableDataSource:
    case M::DataSourceA:
    case M::DataSourceB:
    case M::VisRivURI:
    case M::Error: decode_text(m); break;
    case M::CameraPosition:
    case M::CameraFocalPoint:
    case M::BackgroundColor: decode_vec3(m); break;
    case M::Weighting:
    case M::IsoSurfaceValue: decode_scalar(m); break;
    case M::Clipping:
    case M::VisibleSimulationArea: decode_box(m); break;
    case M::TransferFunctionA:
    case M::TransferFunctionB: decode_table(m); break;
    case M::VisListLength: decode_count(m); break;
    case M::Authenticate: decode_authenticate(m); break;
    case M::SceneUpdate:
        if (m.payload.size() > kMaxSceneBytes) fail(m.id, "a scene document is at most " + std::to_string(kMaxSceneBytes) + " bytes");
        decode_json(m);
        break;
    case M::SceneState: {
        if (m.payload.size() > kMaxSceneBytes) fail(m.id, "a scene document is at most " + std::to_string(kMaxSceneBytes) + " bytes");
        std::string text(m.payload.begin(), m.payload.end());
        decode_json(m);
        try {
            parse_scene(text);
        } catch (const iris::Error& e) {
            fail(m.id, e.what());
        }
        break;
    }
    case M::SimState: decode_sim_state(m); break;
    case M::StreamSettings: decode_stream_settings(m); break;
    case M::RequestImage: decode_image_request(m); break;
    default:  // the empty messages
        expect_size(m, 0);
    }
}

}  // namespace iris::net
