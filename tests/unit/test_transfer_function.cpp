// Transfer functions (docs/SCENE.md, "Transfer functions"): every form bakes to the values its
// formula gives, and bad input names its key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/error.h"
#include "core/transfer_function.h"

namespace iris {
namespace {

constexpr int kLast = kTransferTableSize - 1;

double x_of(int i) { return double(i) / kLast; }

TransferFunction parse(const std::string& text) { return parse_transfer_function(text, "tf"); }

// The message of the error that parsing `text` throws ("" when it does not throw).
std::string error_of(const std::string& text) {
    try {
        parse_transfer_function(text, "sources[0].transfer_function");
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(TransferFunction, DefaultIsGrayscaleWithLinearOpacity) {
    TransferFunction tf = default_transfer_function();
    ASSERT_EQ(tf.table.size(), size_t(kTransferTableSize));
    EXPECT_EQ(tf.spec_json, R"({"colormap":"grayscale","opacity":{"points":[[0,0],[1,1]]}})");
    for (int i : {0, 1, 1000, 2048, kLast}) {
        EXPECT_NEAR(tf.table[i].x, x_of(i), 1e-6);
        EXPECT_NEAR(tf.table[i].y, x_of(i), 1e-6);
        EXPECT_NEAR(tf.table[i].z, x_of(i), 1e-6);
        EXPECT_NEAR(tf.table[i].w, x_of(i), 1e-6);
    }
    EXPECT_EQ(tf.table[kLast].w, 1.0f);
    EXPECT_EQ(tf.table[0].w, 0.0f);
}

TEST(TransferFunction, SpecJsonIsTheCompactAcceptedDocument) {
    TransferFunction tf = parse(R"({ "colormap" : "viridis",  "reverse": false })");
    EXPECT_EQ(tf.spec_json, R"({"colormap":"viridis","reverse":false})");
    // Reading the echo gives the same table.
    TransferFunction again = parse(tf.spec_json);
    EXPECT_EQ(again.spec_json, tf.spec_json);
    for (int i = 0; i < kTransferTableSize; ++i) EXPECT_EQ(again.table[i].w, tf.table[i].w);
}

TEST(TransferFunction, ErfOpacityFollowsTheFormula) {
    struct Case {
        double slope, offset_x, offset_y;
    };
    for (Case c : {Case{5, 0.5, 0.5}, Case{12, 0.3, 0.8}, Case{-3, 0.6, 0.4}}) {
        std::string text = R"({"colormap":"grayscale","opacity":{"erf":{"slope":)" + std::to_string(c.slope) +
                           R"(,"offset_x":)" + std::to_string(c.offset_x) + R"(,"offset_y":)" +
                           std::to_string(c.offset_y) + "}}}";
        TransferFunction tf = parse(text);
        for (int i : {0, 400, 1228, 2047, 2048, 3000, kLast}) {
            double expected = std::erf(c.slope * (x_of(i) - c.offset_x)) * c.offset_y + c.offset_y;
            expected = std::fmin(std::fmax(expected, 0.0), 1.0);
            EXPECT_NEAR(tf.table[i].w, expected, 1e-6) << text << " at entry " << i;
        }
    }
}

TEST(TransferFunction, ErfClampsToOne) {
    // offset_y 0.8 reaches 1.6 at the top: the formula is clamped to [0, 1].
    TransferFunction tf = parse(R"({"colormap":"grayscale","opacity":{"erf":{"slope":10,"offset_x":0.2,"offset_y":0.8}}})");
    EXPECT_EQ(tf.table[kLast].w, 1.0f);
    EXPECT_GE(tf.table[0].w, 0.0f);
}

TEST(TransferFunction, OmittedOpacityIsTheDefaultErf) {
    TransferFunction tf = parse(R"({"colormap":"viridis"})");
    TransferFunction erf = parse(R"({"colormap":"viridis","opacity":{"erf":{"slope":5,"offset_x":0.5,"offset_y":0.5}}})");
    TransferFunction defaults = parse(R"({"colormap":"viridis","opacity":{"erf":{}}})");
    for (int i = 0; i < kTransferTableSize; i += 97) {
        EXPECT_EQ(tf.table[i].w, erf.table[i].w);
        EXPECT_EQ(defaults.table[i].w, erf.table[i].w);
    }
    EXPECT_NEAR(tf.table[0].w, std::erf(-2.5) * 0.5 + 0.5, 1e-6);
}

TEST(TransferFunction, ConstantOpacity) {
    TransferFunction tf = parse(R"({"colormap":"magma","opacity":0.25})");
    for (int i = 0; i < kTransferTableSize; i += 111) EXPECT_EQ(tf.table[i].w, 0.25f);
}

TEST(TransferFunction, OpacityPointsArePiecewiseLinear) {
    TransferFunction tf = parse(R"({"colormap":"grayscale","opacity":{"points":[[0,0],[0.5,1],[1,0.2]]}})");
    for (int i = 0; i < kTransferTableSize; i += 5) {
        double x = x_of(i);
        double expected = x < 0.5 ? 2 * x : 1 + (0.2 - 1) * (x - 0.5) / 0.5;
        EXPECT_NEAR(tf.table[i].w, expected, 1e-6) << i;
    }
    // Points inside (0, 1) hold their end values beyond them.
    TransferFunction inner = parse(R"({"colormap":"grayscale","opacity":{"points":[[0.25,0.1],[0.75,0.9]]}})");
    EXPECT_NEAR(inner.table[0].w, 0.1, 1e-7);
    EXPECT_NEAR(inner.table[kLast].w, 0.9, 1e-7);
    EXPECT_NEAR(sample_transfer_function(inner, 0.5f).w, 0.5, 1e-3);
}

TEST(TransferFunction, ColourPointsArePiecewiseLinear) {
    TransferFunction tf = parse(R"({"points":[[0,1,0,0],[0.5,0,1,0],[1,0,0,1]],"opacity":1})");
    EXPECT_EQ(tf.table[0].x, 1.0f);
    EXPECT_EQ(tf.table[kLast].z, 1.0f);
    for (int i = 0; i < kTransferTableSize; i += 7) {
        double x = x_of(i);
        double r = x < 0.5 ? 1 - 2 * x : 0, g = x < 0.5 ? 2 * x : 2 - 2 * x, b = x < 0.5 ? 0 : 2 * x - 1;
        EXPECT_NEAR(tf.table[i].x, r, 1e-6);
        EXPECT_NEAR(tf.table[i].y, g, 1e-6);
        EXPECT_NEAR(tf.table[i].z, b, 1e-6);
        EXPECT_EQ(tf.table[i].w, 1.0f);
    }
}

TEST(TransferFunction, RepeatedXMakesAStep) {
    TransferFunction tf = parse(R"({"points":[[0,0,0,0],[0.5,0,0,0],[0.5,1,1,1],[1,1,1,1]],"opacity":1})");
    EXPECT_EQ(tf.table[2047].x, 0.0f);  // x just below 0.5
    EXPECT_EQ(tf.table[2048].x, 1.0f);  // x just above 0.5
}

TEST(TransferFunction, TwoEntryTableIsLinear) {
    TransferFunction tf = parse(R"({"table":[[0,0,0,0],[1,0.5,0.25,1]]})");
    EXPECT_EQ(tf.table[0].x, 0.0f);
    EXPECT_EQ(tf.table[kLast].x, 1.0f);
    EXPECT_EQ(tf.table[kLast].y, 0.5f);
    EXPECT_EQ(tf.table[kLast].z, 0.25f);
    EXPECT_EQ(tf.table[kLast].w, 1.0f);
    for (int i = 0; i < kTransferTableSize; ++i) {
        float t = float(x_of(i));
        ASSERT_NEAR(tf.table[i].x, t, 1e-7);
        ASSERT_NEAR(tf.table[i].y, 0.5f * t, 1e-7);
        ASSERT_NEAR(tf.table[i].z, 0.25f * t, 1e-7);
        ASSERT_NEAR(tf.table[i].w, t, 1e-7);
    }
}

// Values exactly representable in float and in short decimals, different in every channel.
float channel(int i, int c) { return float((i * 37 + c * 101) % 1024) / 1024.0f; }

std::string table_document(int entries) {
    std::string text = R"({"table":[)";
    for (int i = 0; i < entries; ++i) {
        text += i ? ",[" : "[";
        for (int c = 0; c < 4; ++c) {
            char number[32];
            std::snprintf(number, sizeof number, "%s%.17g", c ? "," : "", channel(i, c));
            text += number;
        }
        text += "]";
    }
    return text + "]}";
}

TEST(TransferFunction, FullSizeTableIsReproducedExactly) {
    TransferFunction tf = parse(table_document(kTransferTableSize));
    for (int i = 0; i < kTransferTableSize; ++i) {
        ASSERT_EQ(tf.table[i].x, channel(i, 0)) << i;
        ASSERT_EQ(tf.table[i].y, channel(i, 1)) << i;
        ASSERT_EQ(tf.table[i].z, channel(i, 2)) << i;
        ASSERT_EQ(tf.table[i].w, channel(i, 3)) << i;
    }
}

TEST(TransferFunction, TableEntriesOnBakedEntriesAreExact) {
    // 4 entries: 3 segments divide the 4095 of the baked table, entries land on 0, 1365, 2730, 4095.
    TransferFunction tf = parse(table_document(4));
    for (int k = 0; k < 4; ++k) EXPECT_EQ(tf.table[k * 1365].w, channel(k, 3));
    EXPECT_NEAR(tf.table[682].w, channel(0, 3) + (channel(1, 3) - channel(0, 3)) * 682.0 / 1365, 1e-6);
}

TEST(TransferFunction, ReverseFlipsColoursNotOpacity) {
    TransferFunction forward = parse(R"({"colormap":"viridis","opacity":{"points":[[0,0],[1,1]]}})");
    TransferFunction reverse = parse(R"({"colormap":"viridis","opacity":{"points":[[0,0],[1,1]]},"reverse":true})");
    for (int i = 0; i < kTransferTableSize; ++i) {
        ASSERT_EQ(reverse.table[i].x, forward.table[kLast - i].x);
        ASSERT_EQ(reverse.table[i].y, forward.table[kLast - i].y);
        ASSERT_EQ(reverse.table[i].z, forward.table[kLast - i].z);
        ASSERT_EQ(reverse.table[i].w, forward.table[i].w);
    }
}

TEST(TransferFunction, ParaViewPresetIsRescaledToTheUnitRange) {
    const std::string preset =
        R"({"Name":"test","ColorSpace":"RGB","NanColor":[1,1,0],)"
        R"("RGBPoints":[-10,0,0,0, 0,1,0,0, 10,1,1,1],"Points":[-10,0,0.5,0, 10,0.8,0.5,0]})";
    for (const std::string& form : {preset, "[" + preset + "]"}) {
        TransferFunction tf = parse(R"({"paraview":)" + form + "}");
        // Data x 0 is the middle of [-10, 10].
        Vec4 middle = sample_transfer_function(tf, 0.5f);
        EXPECT_NEAR(middle.x, 1, 1e-3);
        EXPECT_NEAR(middle.y, 0, 1e-3);
        EXPECT_NEAR(middle.w, 0.4, 1e-3);
        Vec4 quarter = sample_transfer_function(tf, 0.25f);
        EXPECT_NEAR(quarter.x, 0.5, 1e-3);
        EXPECT_NEAR(quarter.w, 0.2, 1e-3);
        EXPECT_NEAR(tf.table[kLast].y, 1, 1e-6);
        EXPECT_NEAR(tf.table[kLast].w, 0.8, 1e-6);
    }
}

TEST(TransferFunction, ParaViewOpacityPointsBeyondTheColourRange) {
    // Points span [0, 20] while colours span [0, 10]: at colour x 10 (v = 1) the opacity is 0.5.
    TransferFunction tf = parse(R"({"paraview":{"RGBPoints":[0,0,0,0, 10,1,1,1],"Points":[0,0,0.5,0, 20,1,0.5,0]}})");
    EXPECT_NEAR(tf.table[kLast].w, 0.5, 1e-6);
    EXPECT_NEAR(tf.table[0].w, 0, 1e-6);
}

TEST(TransferFunction, ParaViewOpacityFromTheSiblingKeyOrDefault) {
    TransferFunction sibling = parse(R"({"paraview":{"RGBPoints":[0,0,0,0, 1,1,1,1]},"opacity":0.3})");
    EXPECT_EQ(sibling.table[100].w, 0.3f);
    TransferFunction fallback = parse(R"({"paraview":{"RGBPoints":[0,0,0,0, 1,1,1,1]}})");
    TransferFunction erf = parse(R"({"colormap":"grayscale"})");
    for (int i = 0; i < kTransferTableSize; i += 101) EXPECT_EQ(fallback.table[i].w, erf.table[i].w);
    // An explicit "opacity" wins over the preset's Points.
    TransferFunction both = parse(R"({"paraview":{"RGBPoints":[0,0,0,0, 1,1,1,1],"Points":[0,0,0.5,0, 1,1,0.5,0]},"opacity":0.7})");
    EXPECT_EQ(both.table[0].w, 0.7f);
}

TEST(TransferFunction, EveryColormapParsesWithinTheUnitRange) {
    std::vector<std::string> names = colormap_names();
    for (const char* listed : {"red-green", "temperature", "two-hue", "viridis", "inferno", "magma", "plasma",
                               "cividis", "cool-warm", "grayscale"})
        EXPECT_NE(std::find(names.begin(), names.end(), listed), names.end()) << listed;
    for (const std::string& name : names) {
        TransferFunction tf = parse(R"({"colormap":")" + name + R"("})");
        ASSERT_EQ(tf.table.size(), size_t(kTransferTableSize)) << name;
        for (const Vec4& e : tf.table) {
            for (float c : {e.x, e.y, e.z, e.w}) {
                ASSERT_GE(c, 0.0f) << name;
                ASSERT_LE(c, 1.0f) << name;
            }
        }
    }
}

TEST(TransferFunction, ColormapEndsMatchTheirDefinitions) {
    TransferFunction viridis = parse(R"({"colormap":"viridis"})");
    EXPECT_NEAR(viridis.table[0].x, 0x44 / 255.0, 1e-6);
    EXPECT_NEAR(viridis.table[0].y, 0x01 / 255.0, 1e-6);
    EXPECT_NEAR(viridis.table[0].z, 0x54 / 255.0, 1e-6);
    EXPECT_NEAR(viridis.table[kLast].x, 0xFD / 255.0, 1e-6);
    EXPECT_NEAR(viridis.table[kLast].y, 0xE7 / 255.0, 1e-6);
    EXPECT_NEAR(viridis.table[kLast].z, 0x24 / 255.0, 1e-6);
    // Red-green: red low, green high, as in the thesis's figures.
    TransferFunction red_green = parse(R"({"colormap":"red-green"})");
    EXPECT_GT(red_green.table[0].x, red_green.table[0].y);
    EXPECT_GT(red_green.table[kLast].y, red_green.table[kLast].x);
    TransferFunction temperature = parse(R"({"colormap":"temperature"})");
    EXPECT_EQ(temperature.table[0].x, 0.0f);
    EXPECT_EQ(temperature.table[kLast].z, 1.0f);
    TransferFunction gray = parse(R"({"colormap":"grayscale"})");
    EXPECT_NEAR(gray.table[2048].x, x_of(2048), 1e-6);
    TransferFunction cool_warm = parse(R"({"colormap":"cool-warm"})");
    EXPECT_GT(cool_warm.table[0].z, cool_warm.table[0].x);          // blue low
    EXPECT_GT(cool_warm.table[kLast].x, cool_warm.table[kLast].z);  // red high
}

TEST(TransferFunction, UnknownColormapListsTheValidOnes) {
    std::string message = error_of(R"({"colormap":"jet"})");
    EXPECT_NE(message.find("sources[0].transfer_function.colormap"), std::string::npos) << message;
    for (const std::string& name : colormap_names()) EXPECT_NE(message.find(name), std::string::npos) << message;
}

TEST(TransferFunction, SampleInterpolatesAndClamps) {
    TransferFunction tf = parse(R"({"table":[[0,0,0,0],[1,1,1,1]]})");
    EXPECT_EQ(sample_transfer_function(tf, -1).w, 0.0f);
    EXPECT_EQ(sample_transfer_function(tf, 2).w, 1.0f);
    EXPECT_EQ(sample_transfer_function(tf, NAN).w, 0.0f);
    EXPECT_NEAR(sample_transfer_function(tf, 0.3f).w, 0.3f, 1e-6);
    EXPECT_NEAR(sample_transfer_function(tf, 0.5f).x, 0.5f, 1e-6);
}

TEST(TransferFunction, BadInputNamesItsKey) {
    const std::string k = "sources[0].transfer_function";
    struct Case {
        std::string text, expected;
    };
    const Case cases[] = {
        {R"({"colormap":"viridis")", k + ": invalid JSON"},
        {R"([1,2])", k + ": must be an object"},
        {R"({})", k + ": must hold exactly one of"},
        {R"({"colormap":"viridis","table":[[0,0,0,0],[1,1,1,1]]})", k + ": must hold exactly one of"},
        {R"({"colormap":"viridis","gamma":2})", "unknown key '" + k + ".gamma'"},
        {R"({"colormap":3})", k + ".colormap: must be one of"},
        {R"({"colormap":"viridis","reverse":"yes"})", k + ".reverse: must be true or false"},
        {R"({"colormap":"viridis","opacity":"high"})", k + ".opacity: must be"},
        {R"({"colormap":"viridis","opacity":1.5})", k + ".opacity: must be in [0, 1]"},
        {R"({"colormap":"viridis","opacity":{}})", k + ".opacity: must hold exactly one of"},
        {R"({"colormap":"viridis","opacity":{"ramp":1}})", "unknown key '" + k + ".opacity.ramp'"},
        {R"({"colormap":"viridis","opacity":{"erf":{"slope":"5"}}})", k + ".opacity.erf.slope: must be a finite number"},
        {R"({"colormap":"viridis","opacity":{"erf":{"offset_x":null}}})", k + ".opacity.erf.offset_x: must be a finite number"},
        {R"({"colormap":"viridis","opacity":{"erf":{"offset_y":1e300}}})", k + ".opacity.erf.offset_y: must be a finite number"},
        {R"({"colormap":"viridis","opacity":{"erf":{"width":1}}})", "unknown key '" + k + ".opacity.erf.width'"},
        {R"({"colormap":"viridis","opacity":{"erf":[5,0.5,0.5]}})", k + ".opacity.erf: must be an object"},
        {R"({"colormap":"viridis","opacity":{"points":[[0,0]]}})", k + ".opacity.points: must be an array of 2"},
        {R"({"colormap":"viridis","opacity":{"points":[[0,0],[1,-0.1]]}})", k + ".opacity.points[1][1]: must be in [0, 1]"},
        {R"({"colormap":"viridis","opacity":{"points":[[0.5,0],[0.4,1]]}})", k + ".opacity.points[1][0]: x must not decrease"},
        {R"({"colormap":"viridis","opacity":{"points":[[0,0],[1,1,1]]}})", k + ".opacity.points[1]: must be a point [x, a]"},
        {R"({"points":[[0,0,0,0]]})", k + ".points: must be an array of 2"},
        {R"({"points":[[0,0,0,0],[1.2,1,1,1]]})", k + ".points[1][0]: must be in [0, 1]"},
        {R"({"points":[[0,0,0,0],[1,1,1.5,1]]})", k + ".points[1][2]: must be in [0, 1]"},
        {R"({"points":[[0,0,0,0],[1,1,"1",1]]})", k + ".points[1][2]: must be a finite number"},
        {R"({"points":[[0.6,0,0,0],[0.5,1,1,1]]})", k + ".points[1][0]: x must not decrease"},
        {R"({"table":[[0,0,0,0]]})", k + ".table: must be an array of 2 to 4096"},
        {R"({"table":[[0,0,0,0],[1,1,1]]})", k + ".table[1]: must be an entry [r, g, b, a]"},
        {R"({"table":[[0,0,0,0],[1,1,1,2]]})", k + ".table[1][3]: must be in [0, 1]"},
        {R"({"table":[[0,0,0,0],[1,1,1,1]],"opacity":1})", k + ".opacity: does not apply to a table"},
        {R"({"paraview":{"Name":"x"}})", k + ".paraview.RGBPoints: is required"},
        {R"({"paraview":[]})", k + ".paraview: must be a ParaView preset"},
        {R"({"paraview":"Viridis"})", k + ".paraview: must be a ParaView preset object"},
        {R"({"paraview":{"RGBPoints":[0,0,0,0, 1,1,1]}})", k + ".paraview.RGBPoints: must be a flat array"},
        {R"({"paraview":{"RGBPoints":[1,0,0,0, 1,1,1,1]}})", k + ".paraview.RGBPoints: first and last x must differ"},
        {R"({"paraview":{"RGBPoints":[0,0,0,0, 1,1,1,2]}})", k + ".paraview.RGBPoints[7]: must be in [0, 1]"},
        {R"({"paraview":{"RGBPoints":[0,0,0,0, 2,1,1,1, 1,1,1,1]}})", k + ".paraview.RGBPoints[8]: x must not decrease"},
        {R"({"paraview":[{"RGBPoints":[0,0,0,0, 1,1,1,1],"Points":[0,0,0.5,0, 1,3,0.5,0]}]})",
         k + ".paraview[0].Points[5]: must be in [0, 1]"},
    };
    for (const Case& c : cases) {
        std::string message = error_of(c.text);
        EXPECT_NE(message.find(c.expected), std::string::npos) << c.text << "\n  gave: " << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
    // Too many entries: one past the baked table.
    EXPECT_NE(error_of(table_document(kTransferTableSize + 1)).find(k + ".table: must be an array of 2 to 4096"),
              std::string::npos);
}

}  // namespace
}  // namespace iris
