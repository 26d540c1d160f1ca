// Named colormaps as control points for linear interpolation.
//
// The matplotlib maps (viridis, inferno, magma, plasma, cividis) are 17 entries of their published
// 256-entry tables, indices 0, 16, ..., 240 and 255, so each control point sits where its entry
// does (x = index / 255); between them the 8-bit tables are within a few 1/255 of linear.
// cool-warm is every other entry of Moreland's 33-entry table ("Diverging Color Maps for Scientific
// Visualization", 2009). The thesis's three maps (red-green, temperature, two-hue) were not
// published as numbers; these are our readings of them (docs/SCENE.md).
// Values are used as they are: Iris applies no gamma (docs/RENDERING.md, "The contract"), so the
// colour of a fully opaque sample is the colour the published map shows.
#include "core/colormaps.h"

#include <cstdint>

#include "core/transfer_function.h"

namespace iris {
namespace {

struct Stop {
    float x;
    uint32_t rgb;  // 0xRRGGBB
};

// Index into a 256-entry table, as an x in [0, 1].
constexpr float at(int index) { return index / 255.0f; }

constexpr Stop kViridis[] = {
    {at(0), 0x440154},   {at(16), 0x47186A},  {at(32), 0x472C7B},  {at(48), 0x424085},
    {at(64), 0x3A528B},  {at(80), 0x32628D},  {at(96), 0x2C728E},  {at(112), 0x26818E},
    {at(128), 0x20908C}, {at(144), 0x1E9F88}, {at(160), 0x28AE7F}, {at(176), 0x3EBC73},
    {at(192), 0x5EC961}, {at(208), 0x83D34B}, {at(224), 0xADDC30}, {at(240), 0xD7E219},
    {at(255), 0xFDE724},
};

constexpr Stop kInferno[] = {
    {at(0), 0x000003},   {at(16), 0x0A0723},  {at(32), 0x200C4A},  {at(48), 0x3C0965},
    {at(64), 0x570F6D},  {at(80), 0x70196E},  {at(96), 0x892269},  {at(112), 0xA32B61},
    {at(128), 0xBB3754}, {at(144), 0xD14643}, {at(160), 0xE45A31}, {at(176), 0xF1721D},
    {at(192), 0xF98E08}, {at(208), 0xFBAC10}, {at(224), 0xF8CB34}, {at(240), 0xF1E968},
    {at(255), 0xFCFEA4},
};

constexpr Stop kMagma[] = {
    {at(0), 0x000003},   {at(16), 0x0A0722},  {at(32), 0x1C1046},  {at(48), 0x350F6A},
    {at(64), 0x50127B},  {at(80), 0x691C80},  {at(96), 0x822581},  {at(112), 0x9C2E7F},
    {at(128), 0xB63679}, {at(144), 0xD0416F}, {at(160), 0xE65162}, {at(176), 0xF56A5B},
    {at(192), 0xFB8861}, {at(208), 0xFEA671}, {at(224), 0xFEC488}, {at(240), 0xFDE1A3},
    {at(255), 0xFBFCBF},
};

constexpr Stop kPlasma[] = {
    {at(0), 0x0C0786},   {at(16), 0x310496},  {at(32), 0x4C02A1},  {at(48), 0x6500A7},
    {at(64), 0x7E03A7},  {at(80), 0x9511A1},  {at(96), 0xA92395},  {at(112), 0xBB3586},
    {at(128), 0xCB4777}, {at(144), 0xD95969}, {at(160), 0xE56C5B}, {at(176), 0xF0804D},
    {at(192), 0xF89540}, {at(208), 0xFCAC32}, {at(224), 0xFDC427}, {at(240), 0xF8DF24},
    {at(255), 0xEFF821},
};

constexpr Stop kCividis[] = {
    {at(0), 0x00204C},   {at(16), 0x002B68},  {at(32), 0x06366E},  {at(48), 0x2C416B},
    {at(64), 0x414D6B},  {at(80), 0x51586C},  {at(96), 0x60646E},  {at(112), 0x6F6F72},
    {at(128), 0x7C7B78}, {at(144), 0x8C8878}, {at(160), 0x9C9477}, {at(176), 0xACA173},
    {at(192), 0xBDAF6E}, {at(208), 0xCEBD67}, {at(224), 0xE0CB5D}, {at(240), 0xF3DB4F},
    {at(255), 0xFFE945},
};

constexpr Stop kCoolWarm[] = {
    {0.0f, 0x3B4CC0},    {0.0625f, 0x4D68D7}, {0.125f, 0x6282EA}, {0.1875f, 0x779AF7},
    {0.25f, 0x8DB0FE},   {0.3125f, 0xA3C2FF}, {0.375f, 0xB8D0F9}, {0.4375f, 0xCCD9EE},
    {0.5f, 0xDDDDDD},    {0.5625f, 0xECD3C5}, {0.625f, 0xF5C4AD}, {0.6875f, 0xF7B194},
    {0.75f, 0xF49A7B},   {0.8125f, 0xEC7F63}, {0.875f, 0xDE604D}, {0.9375f, 0xCB3E38},
    {1.0f, 0xB40426},
};

// Low values red, high values green, through yellow: the thesis shows the laser's strong field green.
constexpr Stop kRedGreen[] = {{0.0f, 0xFF0000}, {0.5f, 0xFFFF00}, {1.0f, 0x00FF00}};

// Blackbody-like: black, dark red, red, orange, yellow, white.
constexpr Stop kTemperature[] = {
    {0.0f, 0x000000}, {0.2f, 0x600000}, {0.4f, 0xCC1A00},
    {0.6f, 0xFF8000}, {0.8f, 0xFFE033}, {1.0f, 0xFFFFFF},
};

// Diverging blue to orange through a light neutral (ColorBrewer RdBu blues, PuOr oranges).
constexpr Stop kTwoHue[] = {
    {0.0f, 0x2166AC}, {0.25f, 0x92C5DE}, {0.5f, 0xF7F7F7}, {0.75f, 0xFDB863}, {1.0f, 0xE66101},
};

constexpr Stop kGrayscale[] = {{0.0f, 0x000000}, {1.0f, 0xFFFFFF}};

struct Named {
    const char* name;
    const Stop* stops;
    int count;
};

template <int N>
constexpr Named named(const char* name, const Stop (&stops)[N]) {
    return {name, stops, N};
}

// In the order docs/SCENE.md ("Colormaps") lists them; colormap_names() reports this order.
constexpr Named kColormaps[] = {
    named("red-green", kRedGreen), named("temperature", kTemperature), named("two-hue", kTwoHue),
    named("viridis", kViridis),    named("inferno", kInferno),         named("magma", kMagma),
    named("plasma", kPlasma),      named("cividis", kCividis),         named("cool-warm", kCoolWarm),
    named("grayscale", kGrayscale),
};

}  // namespace

bool colormap_lookup(const std::string& name, std::vector<std::array<float, 4>>& points) {
    for (const Named& map : kColormaps) {
        if (name != map.name) continue;
        points.clear();
        for (int i = 0; i < map.count; ++i) {
            uint32_t c = map.stops[i].rgb;
            points.push_back({map.stops[i].x, ((c >> 16) & 0xFF) / 255.0f, ((c >> 8) & 0xFF) / 255.0f,
                              (c & 0xFF) / 255.0f});
        }
        return true;
    }
    return false;
}

std::vector<std::string> colormap_names() {
    std::vector<std::string> names;
    for (const Named& map : kColormaps) names.push_back(map.name);
    return names;
}

}  // namespace iris
