// openPMD files as read_openpmd_mesh sees them: well-formed HDF5 (written here by libhdf5 itself)
// with any openPMD content. The input is a program over a valid file of a vector record E and a
// scalar record rho: for every attribute one byte keeps it, deletes it, writes it as another kind
// (string, vlen string, float, integer), another length, or another value; for every dataset the
// shape, rank, type and storage change the same way; a few bytes change the groups (iteration
// name, a second iteration, a missing component, a record of the wrong kind).
#include <hdf5.h>

#include <cstring>
#include <vector>

#include "openpmd_read.h"

namespace {

// The fuzz input, read front to back; zeros once it runs out (so a short input is the valid file).
struct Bytes {
    const uint8_t* data;
    size_t size, at = 0;
    uint8_t byte() { return at < size ? data[at++] : 0; }
    double number() {
        uint64_t bits = 0;
        for (int i = 0; i < 8; ++i) bits = bits << 8 | byte();
        double v;
        std::memcpy(&v, &bits, 8);
        return v;
    }
    std::string text() {
        std::string s(byte() % 12, '\0');
        for (char& c : s) c = char(byte());
        return s;
    }
};

enum Kind { text, texts, number, numbers };

struct Slot {
    const char* name;
    Kind kind;
    std::vector<std::string> strings;
    std::vector<double> values;
};

void write_attribute(hid_t object, const char* name, Kind kind, bool variable, const std::vector<std::string>& strings,
                     const std::vector<double>& values, int type_choice) {
    bool list = kind == texts || kind == numbers;
    size_t count = (kind == text || kind == texts) ? strings.size() : values.size();
    hsize_t n = count;
    hid_t space = !list ? H5Screate(H5S_SCALAR) : count == 0 ? H5Screate(H5S_NULL) : H5Screate_simple(1, &n, nullptr);
    if (kind == text || kind == texts) {
        hid_t type = H5Tcopy(H5T_C_S1);
        std::vector<std::string> padded = strings;
        if (padded.empty()) padded.push_back("");
        if (variable) {
            H5Tset_size(type, H5T_VARIABLE);
            std::vector<const char*> pointers;
            for (auto& s : padded) pointers.push_back(s.c_str());
            hid_t a = H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
            H5Awrite(a, type, pointers.data());
            H5Aclose(a);
        } else {
            size_t longest = 1;
            for (auto& s : padded) longest = std::max(longest, s.size());
            H5Tset_size(type, longest);
            std::string packed;
            for (auto& s : padded) packed += s + std::string(longest - s.size(), '\0');
            hid_t a = H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
            H5Awrite(a, type, packed.data());
            H5Aclose(a);
        }
        H5Tclose(type);
    } else {
        hid_t types[4] = {H5T_NATIVE_DOUBLE, H5T_NATIVE_FLOAT, H5T_NATIVE_INT32, H5T_NATIVE_UINT8};
        hid_t type = types[type_choice % 4];
        std::vector<double> v = values.empty() ? std::vector<double>{0} : values;
        hid_t a = H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
        H5Awrite(a, H5T_NATIVE_DOUBLE, v.data());  // converted (and clipped) by HDF5
        H5Aclose(a);
    }
    H5Sclose(space);
}

// Writes `slots` on `object`, each as the input says.
void write_slots(hid_t object, std::vector<Slot> slots, Bytes& in) {
    for (Slot& s : slots) {
        uint8_t op = in.byte();
        Kind kind = s.kind;
        bool is_text = kind == text || kind == texts;
        switch (op % 10) {
            case 4: continue;  // missing
            case 5: kind = is_text ? (kind == text ? number : numbers) : (kind == number ? text : texts); break;
            case 6: kind = kind == text ? texts : kind == texts ? text : kind == number ? numbers : number; break;
            case 7:
                if (is_text) s.strings.resize(in.byte() % 8, "z");
                else s.values.resize(in.byte() % 9, 1.0);
                break;
            case 8:
                if (is_text) for (auto& v : s.strings) v = in.text();
                else for (auto& v : s.values) v = in.number();
                break;
            default: break;  // as written by Iris
        }
        if ((kind == text || kind == texts) != is_text) {  // another kind: made-up content of it
            if (is_text) s.values.assign(s.strings.size(), 1.0);
            else s.strings.assign(s.values.size(), "1");
        }
        write_attribute(object, s.name, kind, op & 0x10, s.strings, s.values, op >> 5);
    }
}

std::vector<Slot> record_slots() {
    return {{"geometry", text, {"cartesian"}, {}},        {"dataOrder", text, {"C"}, {}},
            {"axisLabels", texts, {"z", "y", "x"}, {}},   {"gridSpacing", numbers, {}, {3e-7, 2e-7, 1e-7}},
            {"gridGlobalOffset", numbers, {}, {0, 1e-6, 0}}, {"gridUnitSI", number, {}, {1}},
            {"unitDimension", numbers, {}, {1, 1, -3, -1, 0, 0, 0}}, {"timeOffset", number, {}, {0}},
            {"fieldSmoothing", text, {"none"}, {}}};
}

std::vector<Slot> component_slots() { return {{"unitSI", number, {}, {2}}, {"position", numbers, {}, {0, 0, 0.5}}}; }

hid_t dataset(hid_t parent, const char* name, Bytes& in) {
    uint8_t op = in.byte();
    hsize_t shape[4] = {3, 2, 4, 1};
    int rank = 3;
    if (op % 4 == 1) {
        rank = 1 + in.byte() % 4;
        for (int a = 0; a < 4; ++a) shape[a] = in.byte() % 5;
    }
    if (op % 4 == 2) shape[0] = hsize_t(1) << (in.byte() % 40);  // large, with nothing stored
    hid_t types[4] = {H5T_IEEE_F32LE, H5T_IEEE_F64BE, H5T_STD_I32LE, H5T_IEEE_F32LE};
    hid_t space = H5Screate_simple(rank, shape, nullptr);
    hid_t create = H5Pcreate(H5P_DATASET_CREATE);
    bool chunked = op & 0x10;
    if (chunked) {
        hsize_t chunk[4] = {1, 1, 1, 1};
        H5Pset_chunk(create, rank, chunk);
        H5Pset_deflate(create, 1);
    }
    hid_t d = H5Dcreate2(parent, name, types[(op >> 2) % 4], space, H5P_DEFAULT, create, H5P_DEFAULT);
    hsize_t count = 1;
    for (int a = 0; a < rank; ++a) count *= shape[a];
    if (d >= 0 && !(op & 0x20) && count <= 4096) {  // written, or left without storage
        std::vector<float> values(count, 1.5f);
        if (op & 0x40 && count > 0) values[0] = in.number();
        H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    }
    H5Pclose(create);
    H5Sclose(space);
    return d;
}

void write_file(const std::string& path, Bytes& in) {
    uint8_t shape = in.byte();
    hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    write_slots(file,
                {{"openPMD", text, {"1.1.0"}, {}},
                 {"openPMDextension", number, {}, {1}},
                 {"basePath", text, {"/data/%T/"}, {}},
                 {"meshesPath", text, {"meshes/"}, {}},
                 {"particlesPath", text, {"particles/"}, {}},
                 {"iterationEncoding", text, {"fileBased"}, {}},
                 {"iterationFormat", text, {"simData_%T.h5"}, {}},
                 {"software", text, {"Iris"}, {}}},
                in);
    hid_t data = H5Gcreate2(file, "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const char* names[4] = {"7", "abc", "99999999999999999999", ""};
    const char* step = shape & 3 ? names[shape & 3] : "7";
    hid_t it = H5Gcreate2(data, step[0] ? step : "7", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (shape & 4) H5Gclose(H5Gcreate2(data, "8", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    write_slots(it, {{"time", number, {}, {7e-16}}, {"dt", number, {}, {1e-16}}, {"timeUnitSI", number, {}, {1}}}, in);
    hid_t meshes = H5Gcreate2(it, "meshes", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    write_slots(meshes,
                {{"fieldSolver", text, {"Yee"}, {}},
                 {"fieldBoundary", texts, {"open", "open", "periodic", "periodic", "open", "open"}, {}},
                 {"particleBoundary", texts, {"absorbing", "absorbing", "periodic", "periodic", "absorbing", "absorbing"}, {}},
                 {"currentSmoothing", text, {"none"}, {}},
                 {"chargeCorrection", text, {"none"}, {}}},
                in);
    // E: a group of x, y, z (or, mutated, a dataset); rho: a dataset (or a group).
    for (int r = 0; r < 2; ++r) {
        const char* name = r == 0 ? "E" : "rho";
        bool group = (r == 0) != bool(shape & (8 << r));
        if (group) {
            hid_t g = H5Gcreate2(meshes, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
            write_slots(g, record_slots(), in);
            int components = shape & 32 ? 2 : 3;
            for (int c = 0; c < components; ++c) {
                hid_t d = dataset(g, c == 0 ? "x" : c == 1 ? "y" : "z", in);
                write_slots(d, component_slots(), in);
                H5Dclose(d);
            }
            H5Gclose(g);
        } else {
            hid_t d = dataset(meshes, name, in);
            std::vector<Slot> slots = record_slots();
            for (auto& s : component_slots()) slots.push_back(s);
            write_slots(d, slots, in);
            H5Dclose(d);
        }
    }
    H5Gclose(meshes);
    H5Gclose(it);
    H5Gclose(data);
    H5Fclose(file);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static bool quiet = (H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr), true);
    (void)quiet;
    Bytes in{data, size};
    std::string path = iris::fuzz::as_file(nullptr, 0, ".h5");
    write_file(path, in);
    iris::fuzz::read_and_check(path);
    return 0;
}
