#include "io/openpmd.h"

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <limits>
#include <set>
#include <type_traits>

#include "core/error.h"

#ifndef IRIS_VERSION
#define IRIS_VERSION "unknown"
#endif

namespace iris {

namespace {

// ---- HDF5 plumbing -------------------------------------------------------------------------

// An HDF5 identifier, closed by its own close function when it goes out of scope.
class Id {
public:
    Id() = default;
    Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
    Id(Id&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
    Id& operator=(Id&& other) noexcept {
        std::swap(id_, other.id_);
        std::swap(close_, other.close_);
        return *this;
    }
    Id(const Id&) = delete;
    Id& operator=(const Id&) = delete;
    ~Id() { reset(); }
    operator hid_t() const { return id_; }
    bool valid() const { return id_ >= 0; }
    // Closes now and reports whether that succeeded (closing a file flushes it).
    bool reset() {
        herr_t status = 0;
        if (id_ >= 0 && close_) status = close_(id_);
        id_ = -1;
        return status >= 0;
    }

private:
    hid_t id_ = -1;
    herr_t (*close_)(hid_t) = nullptr;
};

// HDF5 prints its whole error stack to stderr by default; Iris reports one line instead, built
// from the most specific entry of the stack.
void quiet_hdf5() {
    static bool quiet = (H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr), true);
    (void)quiet;
}

herr_t most_specific(unsigned n, const H5E_error2_t* entry, void* out) {
    if (n == 0 && entry->desc) *static_cast<std::string*>(out) = entry->desc;
    return 0;
}

std::string hdf5_reason() {
    std::string why;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, most_specific, &why);
    H5Eclear2(H5E_DEFAULT);
    return why.empty() ? "HDF5 error" : why;
}

hid_t checked(hid_t id, const std::string& what) {
    if (id < 0) throw Error(what + " (" + hdf5_reason() + ")");
    return id;
}

// ---- writing attributes --------------------------------------------------------------------

// Strings are fixed-length, null-terminated ASCII, as openPMD-api writes them (h5py reads bytes).
Id string_type(size_t length) {
    Id type(checked(H5Tcopy(H5T_C_S1), "string type"), H5Tclose);
    checked(H5Tset_size(type, std::max<size_t>(length, 1) + 1), "string type");
    checked(H5Tset_strpad(type, H5T_STR_NULLTERM), "string type");
    return type;
}

void write_attribute(hid_t object, const char* name, hid_t type, hid_t space, const void* value) {
    Id attribute(checked(H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT),
                         std::string("cannot create attribute ") + name),
                 H5Aclose);
    checked(H5Awrite(attribute, type, value), std::string("cannot write attribute ") + name);
}

void set_string(hid_t object, const char* name, const std::string& value) {
    Id type = string_type(value.size());
    Id space(checked(H5Screate(H5S_SCALAR), "dataspace"), H5Sclose);
    std::string padded = value;
    padded.resize(H5Tget_size(type), '\0');
    write_attribute(object, name, type, space, padded.data());
}

void set_strings(hid_t object, const char* name, const std::vector<std::string>& values) {
    size_t longest = 0;
    for (const auto& v : values) longest = std::max(longest, v.size());
    Id type = string_type(longest);
    size_t size = H5Tget_size(type);
    std::string packed(size * values.size(), '\0');
    for (size_t i = 0; i < values.size(); ++i) packed.replace(i * size, values[i].size(), values[i]);
    hsize_t count = values.size();
    Id space(checked(H5Screate_simple(1, &count, nullptr), "dataspace"), H5Sclose);
    write_attribute(object, name, type, space, packed.data());
}

void set_doubles(hid_t object, const char* name, const std::vector<double>& values) {
    hsize_t count = values.size();
    Id space(checked(H5Screate_simple(1, &count, nullptr), "dataspace"), H5Sclose);
    write_attribute(object, name, H5T_NATIVE_DOUBLE, space, values.data());
}

void set_double(hid_t object, const char* name, double value) {
    Id space(checked(H5Screate(H5S_SCALAR), "dataspace"), H5Sclose);
    write_attribute(object, name, H5T_NATIVE_DOUBLE, space, &value);
}

void set_uint32(hid_t object, const char* name, uint32_t value) {
    Id space(checked(H5Screate(H5S_SCALAR), "dataspace"), H5Sclose);
    write_attribute(object, name, H5T_NATIVE_UINT32, space, &value);
}

// ---- the collective write ------------------------------------------------------------------

// What each rank tells rank 0 about each of its records.
enum Field { lo_x, lo_y, lo_z, hi_x, hi_y, hi_z, components, has_data, name_hash, kFields };

long long hash_name(const std::string& name) {
    uint32_t h = 2166136261u;  // FNV-1a: only to tell names apart across ranks
    for (unsigned char c : name) h = (h ^ c) * 16777619u;
    return h;
}

long long volume(const long long* d) {
    return std::max(0LL, d[hi_x] - d[lo_x]) * std::max(0LL, d[hi_y] - d[lo_y]) * std::max(0LL, d[hi_z] - d[lo_z]);
}

std::string brick_text(const long long* d) {
    char text[160];
    std::snprintf(text, sizeof text, "[%lld %lld %lld, %lld %lld %lld)", d[lo_x], d[lo_y], d[lo_z], d[hi_x],
                  d[hi_y], d[hi_z]);
    return text;
}

// The first reason the gathered bricks cannot be written, or "".
std::string check_bricks(const std::vector<OpenPMDMesh>& meshes, const OpenPMDGrid& grid,
                         const std::vector<long long>& all, int ranks) {
    int count = int(meshes.size());
    long long total = (long long)grid.cells.x * grid.cells.y * grid.cells.z;
    for (int m = 0; m < count; ++m) {
        const std::string& name = meshes[m].name;
        long long covered = 0;
        for (int r = 0; r < ranks; ++r) {
            const long long* d = &all[(size_t(r) * count + m) * kFields];
            std::string where = "openPMD record " + name + ", rank " + std::to_string(r) + ": ";
            if (d[name_hash] != hash_name(name)) return where + "record list differs from rank 0's";
            if (d[components] != meshes[m].components) return where + "component count differs from rank 0's";
            for (int a = 0; a < 3; ++a)
                if (d[lo_x + a] < 0 || d[hi_x + a] > grid.cells[a] || d[lo_x + a] > d[hi_x + a])
                    return where + "brick " + brick_text(d) + " is not inside the grid";
            if (volume(d) > 0 && !d[has_data]) return where + "brick has no data";
            covered += volume(d);
            for (int q = 0; q < r; ++q) {
                const long long* e = &all[(size_t(q) * count + m) * kFields];
                bool overlap = volume(d) > 0 && volume(e) > 0;
                for (int a = 0; a < 3; ++a)
                    overlap = overlap && d[lo_x + a] < e[hi_x + a] && e[lo_x + a] < d[hi_x + a];
                if (overlap) return where + "brick " + brick_text(d) + " overlaps rank " + std::to_string(q) + "'s";
            }
        }
        if (covered != total)
            return "openPMD record " + name + ": the bricks cover " + std::to_string(covered) + " of the grid's " +
                   std::to_string(total) + " cells";
    }
    return "";
}

// The first reason rank 0's description cannot be written, or "".
std::string check_description(const OpenPMDIteration& iteration, const OpenPMDGrid& grid,
                              const std::vector<OpenPMDMesh>& meshes) {
    if (!std::isfinite(iteration.time) || !std::isfinite(iteration.dt)) return "openPMD: time and dt must be finite";
    for (int a = 0; a < 3; ++a) {
        if (grid.cells[a] < 1) return "openPMD: grid cells must be positive";
        if (!(grid.cell_size[a] > 0) || !std::isfinite(grid.cell_size[a])) return "openPMD: cell size must be positive";
    }
    std::set<std::string> names;
    for (const auto& m : meshes) {
        std::string where = "openPMD record '" + m.name + "': ";
        if (m.name.empty() || m.name == "." || m.name == ".." || m.name.find_first_of("/\\") != std::string::npos)
            return where + "name must be a non-empty word without '/'";
        if (!names.insert(m.name).second) return where + "given twice";
        if (m.components != 1 && m.components != 3) return where + "components must be 1 or 3";
        if (!std::isfinite(m.unit_si) || !std::isfinite(m.time_offset)) return where + "unitSI and timeOffset must be finite";
        for (double p : m.unit_dimension)
            if (!std::isfinite(p)) return where + "unitDimension must be finite";
        for (int c = 0; c < m.components; ++c)
            for (int a = 0; a < 3; ++a)
                if (!(m.position[c][a] >= 0 && m.position[c][a] < 1)) return where + "position must lie in [0, 1)";
    }
    if (iteration.current_smoothing != "none" && iteration.current_smoothing_parameters.empty())
        return "openPMD: currentSmoothing '" + iteration.current_smoothing + "' needs its parameters";
    return "";
}

std::string now_text() {
    std::time_t t = std::time(nullptr);
    std::tm local{};
    localtime_r(&t, &local);
    char text[64];
    std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S %z", &local);  // the standard's date format
    return text;
}

const char* kComponentNames[3] = {"x", "y", "z"};

// Rank 0's open file: the metadata written, one dataset per record component waiting for data.
struct OpenFile {
    Id file;
    std::vector<std::vector<Id>> datasets;           // [record][component]
    std::vector<std::vector<Id>> particle_datasets;  // [species][kParticleDatasets]
};

// A particle record component's dataset, in the order the data are sent: per species position
// x y z, positionOffset x y z, momentum x y z, weighting.
constexpr int kParticleDatasets = 10;

void set_record_attributes(hid_t record, std::array<double, 7> dimension, double time_offset, uint32_t macro_weighted,
                           double weighting_power) {
    set_doubles(record, "unitDimension", std::vector<double>(dimension.begin(), dimension.end()));
    set_double(record, "timeOffset", time_offset);
    set_uint32(record, "macroWeighted", macro_weighted);
    set_double(record, "weightingPower", weighting_power);
}

void create_species(hid_t particles, const OpenPMDSpecies& sp, long long total, const OpenPMDGrid& grid,
                    std::vector<Id>& datasets) {
    const std::string what = "cannot create species " + sp.name;
    Id group(checked(H5Gcreate2(particles, sp.name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), what), H5Gclose);
    set_double(group, "particleShape", sp.particle_shape);
    set_string(group, "currentDeposition", "Esirkepov");
    set_string(group, "particlePush", sp.particle_push);
    set_string(group, "particleInterpolation", "uniform");  // the staggered grid, the deposit's shape
    set_string(group, "particleSmoothing", "none");
    hsize_t n[1] = {hsize_t(total)};
    Id space(checked(H5Screate_simple(1, n, nullptr), "dataspace"), H5Sclose);
    const std::array<double, 7> length{1, 0, 0, 0, 0, 0, 0}, momentum{1, 1, -1, 0, 0, 0, 0}, none{};
    auto vector_record = [&](const char* name, hid_t type, std::array<double, 7> dimension, double time_offset,
                             double weighting_power, const double unit[3]) {
        Id record(checked(H5Gcreate2(group, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), what), H5Gclose);
        set_record_attributes(record, dimension, time_offset, 0, weighting_power);
        for (int c = 0; c < 3; ++c) {
            Id dataset(checked(H5Dcreate2(record, kComponentNames[c], type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), what),
                       H5Dclose);
            set_double(dataset, "unitSI", unit[c]);
            datasets.push_back(std::move(dataset));
        }
    };
    const double cell[3] = {grid.cell_size[0], grid.cell_size[1], grid.cell_size[2]};
    const double mc = sp.mass * 299792458.0;
    const double per_momentum[3] = {mc, mc, mc};
    vector_record("position", H5T_IEEE_F32LE, length, 0.0, 0.0, cell);
    vector_record("positionOffset", H5T_STD_I32LE, length, 0.0, 0.0, cell);
    vector_record("momentum", H5T_IEEE_F32LE, momentum, sp.momentum_time_offset, 1.0, per_momentum);
    Id weighting(checked(H5Dcreate2(group, "weighting", H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), what),
                 H5Dclose);
    set_record_attributes(weighting, none, 0.0, 1, 1.0);
    set_double(weighting, "unitSI", 1.0);
    datasets.push_back(std::move(weighting));
    // Constant records: a group holding the value (SI) and the shape instead of a dataset.
    auto constant = [&](const char* name, double value, std::array<double, 7> dimension) {
        Id record(checked(H5Gcreate2(group, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), what), H5Gclose);
        set_record_attributes(record, dimension, 0.0, 0, 1.0);
        set_double(record, "unitSI", 1.0);
        set_double(record, "value", value);
        Id shape_space(checked(H5Screate_simple(1, std::array<hsize_t, 1>{1}.data(), nullptr), "dataspace"), H5Sclose);
        uint64_t shape = uint64_t(total);
        write_attribute(record, "shape", H5T_STD_U64LE, shape_space, &shape);
    };
    constant("charge", sp.charge, {0, 0, 1, 1, 0, 0, 0});  // A s
    constant("mass", sp.mass, {0, 1, 0, 0, 0, 0, 0});      // kg
}

OpenFile create_file(const std::string& temporary, const std::string& format, const OpenPMDIteration& iteration,
                     const OpenPMDGrid& grid, const std::vector<OpenPMDMesh>& meshes,
                     const std::vector<OpenPMDSpecies>& species, const std::vector<long long>& totals) {
    OpenFile out;
    out.file = Id(checked(H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "cannot create"),
                  H5Fclose);
    hid_t root = out.file;
    set_string(root, "openPMD", "1.1.0");
    set_uint32(root, "openPMDextension", 1);  // ED-PIC's id (a bit mask of extensions)
    set_string(root, "basePath", "/data/%T/");
    set_string(root, "meshesPath", "meshes/");
    set_string(root, "particlesPath", "particles/");
    set_string(root, "iterationEncoding", "fileBased");
    set_string(root, "iterationFormat", format);
    set_string(root, "software", "Iris");
    set_string(root, "softwareVersion", IRIS_VERSION);
    set_string(root, "date", now_text());

    Id data(checked(H5Gcreate2(root, "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "cannot create /data"), H5Gclose);
    std::string step = std::to_string(iteration.index);
    Id it(checked(H5Gcreate2(data, step.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "cannot create iteration"),
          H5Gclose);
    set_double(it, "time", iteration.time);
    set_double(it, "dt", iteration.dt);
    set_double(it, "timeUnitSI", 1.0);  // time and dt are in seconds

    Id group(checked(H5Gcreate2(it, "meshes", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "cannot create meshes"), H5Gclose);
    std::vector<std::string> field_boundary, particle_boundary;
    for (int a = 2; a >= 0; --a)  // z, y, x like axisLabels; lower then upper side
        for (int side = 0; side < 2; ++side) {
            field_boundary.push_back(grid.periodic[a] ? "periodic" : "open");
            particle_boundary.push_back(grid.periodic[a] ? "periodic" : "absorbing");
        }
    set_string(group, "fieldSolver", iteration.field_solver);
    set_strings(group, "fieldBoundary", field_boundary);
    set_strings(group, "particleBoundary", particle_boundary);
    set_string(group, "currentSmoothing", iteration.current_smoothing);
    if (iteration.current_smoothing != "none")
        set_string(group, "currentSmoothingParameters", iteration.current_smoothing_parameters);
    set_string(group, "chargeCorrection", "none");

    hsize_t shape[3] = {hsize_t(grid.cells.z), hsize_t(grid.cells.y), hsize_t(grid.cells.x)};
    Id space(checked(H5Screate_simple(3, shape, nullptr), "dataspace"), H5Sclose);
    for (const auto& m : meshes) {
        std::string what = "cannot create record " + m.name;
        // A scalar record is one dataset holding both the record's and the component's attributes.
        Id record = m.components == 1
                        ? Id(checked(H5Dcreate2(group, m.name.c_str(), H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT,
                                                H5P_DEFAULT), what),
                             H5Dclose)
                        : Id(checked(H5Gcreate2(group, m.name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), what),
                             H5Gclose);
        set_string(record, "geometry", "cartesian");
        set_string(record, "dataOrder", "C");
        set_strings(record, "axisLabels", {"z", "y", "x"});
        set_doubles(record, "gridSpacing", {grid.cell_size[2], grid.cell_size[1], grid.cell_size[0]});
        set_doubles(record, "gridGlobalOffset", {grid.window_offset.z * grid.cell_size[2],
                                                 grid.window_offset.y * grid.cell_size[1],
                                                 grid.window_offset.x * grid.cell_size[0]});
        set_double(record, "gridUnitSI", 1.0);  // gridSpacing and gridGlobalOffset are in metres
        set_doubles(record, "unitDimension", std::vector<double>(m.unit_dimension.begin(), m.unit_dimension.end()));
        set_double(record, "timeOffset", m.time_offset);
        set_string(record, "fieldSmoothing", "none");
        out.datasets.emplace_back();
        for (int c = 0; c < m.components; ++c) {
            Id dataset = m.components == 1
                             ? std::move(record)
                             : Id(checked(H5Dcreate2(record, kComponentNames[c], H5T_IEEE_F32LE, space, H5P_DEFAULT,
                                                     H5P_DEFAULT, H5P_DEFAULT), what),
                                  H5Dclose);
            set_double(dataset, "unitSI", m.unit_si);
            const Vec3& p = m.position[c];
            set_doubles(dataset, "position", {p.z, p.y, p.x});
            out.datasets.back().push_back(std::move(dataset));
        }
    }
    if (!species.empty()) {
        Id particles(checked(H5Gcreate2(it, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "cannot create particles"),
                     H5Gclose);
        for (size_t s = 0; s < species.size(); ++s) {
            out.particle_datasets.emplace_back();
            create_species(particles, species[s], totals[s], grid, out.particle_datasets.back());
        }
    }
    return out;
}

void write_brick(hid_t dataset, const long long* d, const float* values) {
    hsize_t start[3] = {hsize_t(d[lo_z]), hsize_t(d[lo_y]), hsize_t(d[lo_x])};
    hsize_t count[3] = {hsize_t(d[hi_z] - d[lo_z]), hsize_t(d[hi_y] - d[lo_y]), hsize_t(d[hi_x] - d[lo_x])};
    Id file_space(checked(H5Dget_space(dataset), "dataspace"), H5Sclose);
    checked(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, count, nullptr), "hyperslab");
    Id memory_space(checked(H5Screate_simple(3, count, nullptr), "dataspace"), H5Sclose);
    checked(H5Dwrite(dataset, H5T_NATIVE_FLOAT, memory_space, file_space, H5P_DEFAULT, values), "write failed");
}

// Rank r's particles at [offset, offset + count) of a species' 1D dataset.
void write_particles(hid_t dataset, long long offset, long long count, hid_t memory_type, const void* values) {
    if (count == 0) return;
    hsize_t start[1] = {hsize_t(offset)}, n[1] = {hsize_t(count)};
    Id file_space(checked(H5Dget_space(dataset), "dataspace"), H5Sclose);
    checked(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, n, nullptr), "hyperslab");
    Id memory_space(checked(H5Screate_simple(1, n, nullptr), "dataspace"), H5Sclose);
    checked(H5Dwrite(dataset, memory_type, memory_space, file_space, H5P_DEFAULT, values), "write failed");
}

// MPI counts are int: large bricks travel in pieces.
constexpr long long kPiece = 1LL << 26;

template <typename T>
MPI_Datatype mpi_type() {
    return std::is_same_v<T, float> ? MPI_FLOAT : MPI_INT32_T;
}

template <typename T>
void send_values(MPI_Comm comm, const T* values, long long n) {
    for (long long at = 0; at < n; at += kPiece)
        MPI_Send(values + at, int(std::min(kPiece, n - at)), mpi_type<T>(), 0, 0, comm);
}

template <typename T>
void receive_values(MPI_Comm comm, int from, T* values, long long n) {
    for (long long at = 0; at < n; at += kPiece)
        MPI_Recv(values + at, int(std::min(kPiece, n - at)), mpi_type<T>(), from, 0, comm, MPI_STATUS_IGNORE);
}

void send_floats(MPI_Comm comm, const float* values, long long n) { send_values(comm, values, n); }
void receive_floats(MPI_Comm comm, int from, float* values, long long n) { receive_values(comm, from, values, n); }

// This rank's positionOffset columns: the window cells plus the window's offset.
std::array<std::vector<int32_t>, 3> offset_cells(const OpenPMDSpecies& sp, const OpenPMDGrid& grid) {
    std::array<std::vector<int32_t>, 3> out;
    for (int a = 0; a < 3; ++a) {
        out[size_t(a)].resize(size_t(sp.count));
        for (long long i = 0; i < sp.count; ++i) out[size_t(a)][size_t(i)] = sp.cell[a][i] + grid.window_offset[a];
    }
    return out;
}

// Rank 0's verdict to every rank: all throw the same line, or none does.
void agree(MPI_Comm comm, std::string error) {
    int length = int(error.size());
    MPI_Bcast(&length, 1, MPI_INT, 0, comm);
    if (length == 0) return;
    error.resize(size_t(length));
    MPI_Bcast(error.data(), length, MPI_CHAR, 0, comm);
    throw Error(error);
}

struct Duplicate {
    MPI_Comm comm = MPI_COMM_NULL;
    ~Duplicate() {
        if (comm != MPI_COMM_NULL) MPI_Comm_free(&comm);
    }
};

std::string expand(const std::string& pattern, uint64_t index) {
    size_t at = pattern.rfind("%T");
    if (at == std::string::npos || pattern.find('/', at) != std::string::npos)
        throw Error("openPMD file '" + pattern + "': the file name must contain %T (the iteration)");
    return pattern.substr(0, at) + std::to_string(index) + pattern.substr(at + 2);
}

}  // namespace

std::string write_openpmd(MPI_Comm comm_in, const std::string& file_pattern, const OpenPMDIteration& iteration,
                          const OpenPMDGrid& grid, const std::vector<OpenPMDMesh>& meshes,
                          const std::vector<OpenPMDSpecies>& species) {
    quiet_hdf5();
    std::string path = expand(file_pattern, iteration.index);  // the same pattern on every rank
    size_t slash = file_pattern.rfind('/');
    std::string format = slash == std::string::npos ? file_pattern : file_pattern.substr(slash + 1);
    std::string temporary = path + ".part";

    Duplicate own;  // private tags: the simulation's own messages cannot match the bricks
    MPI_Comm_dup(comm_in, &own.comm);
    MPI_Comm comm = own.comm;
    int rank = 0, ranks = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &ranks);

    // 1. Every rank's bricks to rank 0.
    int count = int(meshes.size()), extremes[2] = {count, -count};
    MPI_Allreduce(MPI_IN_PLACE, extremes, 2, MPI_INT, MPI_MAX, comm);
    if (extremes[0] != -extremes[1])
        throw Error("openPMD: the ranks give different numbers of records");  // known to every rank alike
    std::vector<long long> mine(size_t(count) * kFields), all(rank == 0 ? mine.size() * ranks : 0);
    for (int m = 0; m < count; ++m) {
        const OpenPMDMesh& r = meshes[m];
        long long* d = &mine[size_t(m) * kFields];
        for (int a = 0; a < 3; ++a) {
            d[lo_x + a] = r.lo[a];
            d[hi_x + a] = r.hi[a];
        }
        d[components] = r.components;
        d[has_data] = 1;
        for (int c = 0; c < std::clamp(r.components, 1, 3); ++c) d[has_data] &= r.data[c] != nullptr;
        d[name_hash] = hash_name(r.name);
    }
    MPI_Gather(mine.data(), int(mine.size()), MPI_LONG_LONG, all.data(), int(mine.size()), MPI_LONG_LONG, 0, comm);
    // Every rank's particle count per species: the datasets' sizes and each rank's offset.
    const int species_count = int(species.size());
    int species_extremes[2] = {species_count, -species_count};
    MPI_Allreduce(MPI_IN_PLACE, species_extremes, 2, MPI_INT, MPI_MAX, comm);
    if (species_extremes[0] != -species_extremes[1]) throw Error("openPMD: the ranks give different numbers of species");
    std::vector<long long> counts(static_cast<size_t>(species_count)), all_counts(static_cast<size_t>(species_count) * size_t(ranks));
    for (int s = 0; s < species_count; ++s) counts[size_t(s)] = species[size_t(s)].count;
    MPI_Allgather(counts.data(), species_count, MPI_LONG_LONG, all_counts.data(), species_count, MPI_LONG_LONG, comm);
    int missing = 0;  // a rank with particles but no arrays
    for (const OpenPMDSpecies& sp : species)
        for (int a = 0; a < 3; ++a)
            if (sp.count > 0 && (!sp.cell[a] || !sp.offset[a] || !sp.momentum[a] || !sp.weighting)) missing = 1;
    MPI_Allreduce(MPI_IN_PLACE, &missing, 1, MPI_INT, MPI_MAX, comm);
    if (missing) throw Error("openPMD: a rank gives particles without their data");
    std::vector<long long> totals(size_t(species_count), 0);
    for (int r = 0; r < ranks; ++r)
        for (int s = 0; s < species_count; ++s) totals[size_t(s)] += all_counts[size_t(r) * species_count + s];

    // 2. Rank 0 checks them and writes the metadata.
    std::string error;
    OpenFile file;
    if (rank == 0) {
        error = check_description(iteration, grid, meshes);
        if (error.empty()) error = check_bricks(meshes, grid, all, ranks);
        for (const OpenPMDSpecies& sp : species)
            if (error.empty() && (sp.name.empty() || sp.name.find_first_of("/\\") != std::string::npos || sp.name == "." || sp.name == ".."))
                error = "openPMD species '" + sp.name + "': name must be a non-empty word without '/'";
        if (error.empty()) try {
                file = create_file(temporary, format, iteration, grid, meshes, species, totals);
            } catch (const Error& e) {
                error = path + ": " + e.what();
            }
        if (!error.empty()) {
            file = OpenFile{};
            std::remove(temporary.c_str());
        }
    }
    agree(comm, error);

    // 3. The data, one record component at a time; rank 0 keeps receiving after a failed write so
    // that no rank is left waiting in a send.
    std::vector<float> buffer;
    for (int m = 0; m < count; ++m)
        for (int c = 0; c < meshes[m].components; ++c) {
            if (rank != 0) {
                send_floats(comm, meshes[m].data[c], volume(&mine[size_t(m) * kFields]));
                continue;
            }
            for (int r = 0; r < ranks; ++r) {
                const long long* d = &all[(size_t(r) * count + m) * kFields];
                long long n = volume(d);
                if (n == 0) continue;
                const float* values = meshes[m].data[c];
                if (r != 0) {
                    buffer.resize(size_t(n));
                    receive_floats(comm, r, buffer.data(), n);
                    values = buffer.data();
                }
                if (error.empty()) try {
                        write_brick(file.datasets[m][c], d, values);
                    } catch (const Error& e) {
                        error = path + ": record " + meshes[m].name + ": " + e.what();
                    }
            }
        }

    // 3b. The particles, species by species, dataset by dataset, ranks in order.
    for (int s = 0; s < species_count; ++s) {
        const OpenPMDSpecies& sp = species[size_t(s)];
        const std::array<std::vector<int32_t>, 3> cells_of = offset_cells(sp, grid);
        for (int d = 0; d < kParticleDatasets; ++d) {
            const bool cells = d >= 3 && d < 6;
            const float* floats = d < 3 ? sp.offset[d] : d >= 6 && d < 9 ? sp.momentum[d - 6] : sp.weighting;
            const int32_t* ints = cells ? cells_of[size_t(d - 3)].data() : nullptr;
            if (rank != 0) {
                if (cells) send_values(comm, ints, sp.count);
                else send_values(comm, floats, sp.count);
                continue;
            }
            long long offset = 0;
            std::vector<float> float_buffer;
            std::vector<int32_t> int_buffer;
            for (int r = 0; r < ranks; ++r) {
                const long long n = all_counts[size_t(r) * species_count + s];
                const void* values = cells ? static_cast<const void*>(ints) : static_cast<const void*>(floats);
                if (r != 0 && n > 0) {
                    if (cells) {
                        int_buffer.resize(size_t(n));
                        receive_values(comm, r, int_buffer.data(), n);
                        values = int_buffer.data();
                    } else {
                        float_buffer.resize(size_t(n));
                        receive_values(comm, r, float_buffer.data(), n);
                        values = float_buffer.data();
                    }
                }
                if (error.empty() && n > 0) try {
                        write_particles(file.particle_datasets[size_t(s)][size_t(d)], offset, n,
                                        cells ? H5T_NATIVE_INT32 : H5T_NATIVE_FLOAT, values);
                    } catch (const Error& e) {
                        error = path + ": species " + sp.name + ": " + e.what();
                    }
                offset += n;
            }
        }
    }

    // 4. Closed, then renamed into place.
    if (rank == 0) {
        file.datasets.clear();
        file.particle_datasets.clear();
        if (!file.file.reset() && error.empty()) error = path + ": cannot close (" + hdf5_reason() + ")";
        if (error.empty() && std::rename(temporary.c_str(), path.c_str()) != 0)
            error = path + ": cannot rename from " + temporary + " (" + std::strerror(errno) + ")";
        if (!error.empty()) std::remove(temporary.c_str());
    }
    agree(comm, error);
    return path;
}

// ---- reading -------------------------------------------------------------------------------

namespace {

// Attributes are checked for kind and size before they are read: the file may come from anywhere.
constexpr hssize_t kMaxAttributeElements = 64;
constexpr size_t kMaxStringLength = 4096;

struct Reader {
    std::string path;

    [[noreturn]] void fail(const std::string& why) const { throw Error(path + ": " + why); }

    Id open_attribute(hid_t object, const std::string& where, const char* name, bool required, bool& present) const {
        htri_t exists = H5Aexists(object, name);
        if (exists < 0) fail(where + name + ": " + hdf5_reason());
        present = exists > 0;
        if (!present) {
            if (required) fail(where + name + ": required attribute missing");
            return Id();
        }
        Id attribute(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
        if (!attribute.valid()) fail(where + name + ": " + hdf5_reason());
        return attribute;
    }

    hssize_t elements(hid_t attribute, const std::string& what) const {
        Id space(H5Aget_space(attribute), H5Sclose);
        if (!space.valid()) fail(what + ": " + hdf5_reason());
        H5S_class_t kind = H5Sget_simple_extent_type(space);
        if (kind == H5S_SCALAR) return -1;  // one value, no array
        if (kind != H5S_SIMPLE || H5Sget_simple_extent_ndims(space) != 1) fail(what + ": must be a scalar or a list");
        hssize_t n = H5Sget_simple_extent_npoints(space);
        if (n < 1 || n > kMaxAttributeElements) fail(what + ": unexpected number of values");
        return n;
    }

    // A string or a list of strings, fixed-length or variable-length (as h5py writes them).
    std::vector<std::string> strings(hid_t object, const std::string& where, const char* name, bool required,
                                     bool list) const {
        bool present = false;
        std::string what = where + name;
        Id attribute = open_attribute(object, where, name, required, present);
        if (!present) return {};
        Id type(H5Aget_type(attribute), H5Tclose);
        if (!type.valid() || H5Tget_class(type) != H5T_STRING) fail(what + ": must be a string");
        hssize_t n = elements(attribute, what);
        if ((n < 0) == list) fail(what + (list ? ": must be a list of strings" : ": must be one string"));
        size_t count = size_t(std::max<hssize_t>(n, 1));
        std::vector<std::string> out(count);
        htri_t variable = H5Tis_variable_str(type);
        if (variable < 0) fail(what + ": " + hdf5_reason());
        if (variable) {
            Id memory(H5Tcopy(H5T_C_S1), H5Tclose);
            H5Tset_size(memory, H5T_VARIABLE);
            std::vector<char*> pointers(count, nullptr);
            if (H5Aread(attribute, memory, pointers.data()) < 0) fail(what + ": " + hdf5_reason());
            bool too_long = false;
            for (size_t i = 0; i < count; ++i) {
                if (pointers[i]) {
                    size_t length = strnlen(pointers[i], kMaxStringLength + 1);
                    too_long = too_long || length > kMaxStringLength;
                    out[i].assign(pointers[i], std::min(length, kMaxStringLength));
                }
                H5free_memory(pointers[i]);
            }
            if (too_long) fail(what + ": string too long");
        } else {
            size_t size = H5Tget_size(type);
            if (size == 0 || size > kMaxStringLength) fail(what + ": string too long");
            Id memory(H5Tcopy(H5T_C_S1), H5Tclose);
            H5Tset_size(memory, size);
            H5Tset_strpad(memory, H5T_STR_NULLPAD);  // no terminator needed: each string is cut below
            std::vector<char> bytes(size * count, '\0');
            if (H5Aread(attribute, memory, bytes.data()) < 0) fail(what + ": " + hdf5_reason());
            for (size_t i = 0; i < count; ++i) out[i].assign(&bytes[i * size], strnlen(&bytes[i * size], size));
        }
        return out;
    }

    std::string string(hid_t object, const std::string& where, const char* name, bool required = true) const {
        auto v = strings(object, where, name, required, false);
        return v.empty() ? std::string() : v[0];
    }

    // Numbers of any integer or floating-point kind, converted to double.
    std::vector<double> numbers(hid_t object, const std::string& where, const char* name, int expected) const {
        bool present = false;
        std::string what = where + name;
        Id attribute = open_attribute(object, where, name, true, present);
        Id type(H5Aget_type(attribute), H5Tclose);
        H5T_class_t kind = type.valid() ? H5Tget_class(type) : H5T_NO_CLASS;
        if (kind != H5T_FLOAT && kind != H5T_INTEGER) fail(what + ": must be a number");
        hssize_t n = elements(attribute, what);
        if (std::max<hssize_t>(n, 1) != expected || (expected > 1 && n < 0))
            fail(what + ": must hold " + std::to_string(expected) + (expected == 1 ? " number" : " numbers"));
        std::vector<double> out(static_cast<size_t>(expected));
        if (H5Aread(attribute, H5T_NATIVE_DOUBLE, out.data()) < 0) fail(what + ": " + hdf5_reason());
        for (double v : out)
            if (!std::isfinite(v)) fail(what + ": must be finite");
        return out;
    }

    double number(hid_t object, const std::string& where, const char* name) const {
        return numbers(object, where, name, 1)[0];
    }
};

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* out) {
    auto* names = static_cast<std::vector<std::string>*>(out);
    names->push_back(name);
    return names->size() > 16 ? 1 : 0;  // enough to tell one iteration from many
}

bool is_word(const std::string& name) {
    return !name.empty() && name.size() < 256 && name != "." && name != ".." &&
           name.find_first_of("/\\") == std::string::npos && name.find('\0') == std::string::npos;
}

}  // namespace

std::array<double, 3> xyz_order(const OpenPMDMeshData& mesh, const std::vector<double>& stored) {
    std::array<double, 3> out{0, 0, 0};
    for (size_t n = 0; n < 3 && n < stored.size() && n < mesh.axis_labels.size(); ++n) {
        const std::string& label = mesh.axis_labels[n];
        if (label == "x" || label == "y" || label == "z") out[size_t(label[0] - 'x')] = stored[n];
    }
    return out;
}

OpenPMDMeshData read_openpmd_mesh(const std::string& path, const std::string& name) {
    quiet_hdf5();
    Reader read{path};
    if (!is_word(name)) read.fail("record name '" + name + "' is not a word");
    Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file.valid()) read.fail("cannot open as HDF5 (" + hdf5_reason() + ")");

    OpenPMDMeshData out;
    out.name = name;
    out.openpmd = read.string(file, "/", "openPMD");
    if (out.openpmd.rfind("1.", 0) != 0) read.fail("openPMD version '" + out.openpmd + "' is not 1.x");
    double extension = read.number(file, "/", "openPMDextension");
    if (extension < 0 || extension > 4294967295.0) read.fail("openPMDextension out of range");
    out.openpmd_extension = uint32_t(extension);
    out.base_path = read.string(file, "/", "basePath");
    out.meshes_path = read.string(file, "/", "meshesPath");
    out.particles_path = read.string(file, "/", "particlesPath", false);
    out.iteration_encoding = read.string(file, "/", "iterationEncoding");
    out.iteration_format = read.string(file, "/", "iterationFormat");
    out.software = read.string(file, "/", "software", false);
    out.software_version = read.string(file, "/", "softwareVersion", false);
    out.date = read.string(file, "/", "date", false);
    if (out.base_path != "/data/%T/") read.fail("basePath '" + out.base_path + "' is not /data/%T/");
    std::string meshes = out.meshes_path;
    if (meshes.size() < 2 || meshes.back() != '/' || !is_word(meshes.substr(0, meshes.size() - 1)))
        read.fail("meshesPath '" + meshes + "' is not one group name ending in '/'");

    // The one iteration of a file-based series.
    htri_t has_data = H5Lexists(file, "data", H5P_DEFAULT);
    if (has_data <= 0) read.fail("no /data group");
    Id data(H5Gopen2(file, "data", H5P_DEFAULT), H5Gclose);
    if (!data.valid()) read.fail("/data is not a group");
    std::vector<std::string> steps;
    if (H5Literate(data, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_name, &steps) < 0)
        read.fail("cannot list /data (" + hdf5_reason() + ")");
    if (steps.size() != 1) read.fail("/data holds " + std::to_string(steps.size()) + " iterations, not one");
    const std::string& step = steps[0];
    if (step.empty() || step.size() > 19 || step.find_first_not_of("0123456789") != std::string::npos)
        read.fail("iteration '" + step + "' is not a number");
    out.iteration = std::stoull(step);
    std::string where = "/data/" + step + "/";
    Id it(H5Gopen2(data, step.c_str(), H5P_DEFAULT), H5Gclose);
    if (!it.valid()) read.fail(where + " is not a group");
    out.time = read.number(it, where, "time");
    out.dt = read.number(it, where, "dt");
    out.time_unit_si = read.number(it, where, "timeUnitSI");

    std::string group_name = meshes.substr(0, meshes.size() - 1);
    where += meshes;
    if (H5Lexists(it, group_name.c_str(), H5P_DEFAULT) <= 0) read.fail(where + ": no meshes group");
    Id group(H5Gopen2(it, group_name.c_str(), H5P_DEFAULT), H5Gclose);
    if (!group.valid()) read.fail(where + ": not a group");
    bool ed_pic = out.openpmd_extension & 1u;
    out.field_solver = read.string(group, where, "fieldSolver", ed_pic);
    out.field_boundary = read.strings(group, where, "fieldBoundary", ed_pic, true);
    out.particle_boundary = read.strings(group, where, "particleBoundary", ed_pic, true);
    out.current_smoothing = read.string(group, where, "currentSmoothing", ed_pic);
    out.charge_correction = read.string(group, where, "chargeCorrection", ed_pic);

    // The record: a dataset (scalar record) or a group of x, y, z datasets.
    if (H5Lexists(group, name.c_str(), H5P_DEFAULT) <= 0) read.fail(where + name + ": no such record");
    Id record(H5Oopen(group, name.c_str(), H5P_DEFAULT), H5Oclose);
    if (!record.valid()) read.fail(where + name + ": " + hdf5_reason());
    H5I_type_t kind = H5Iget_type(record);
    if (kind != H5I_DATASET && kind != H5I_GROUP) read.fail(where + name + ": neither a dataset nor a group");
    where += name + "/";
    out.geometry = read.string(record, where, "geometry");
    out.data_order = read.string(record, where, "dataOrder");
    out.axis_labels = read.strings(record, where, "axisLabels", true, true);
    out.grid_spacing = read.numbers(record, where, "gridSpacing", 3);
    out.grid_global_offset = read.numbers(record, where, "gridGlobalOffset", 3);
    out.grid_unit_si = read.number(record, where, "gridUnitSI");
    auto dimension = read.numbers(record, where, "unitDimension", 7);
    std::copy(dimension.begin(), dimension.end(), out.unit_dimension.begin());
    out.time_offset = read.number(record, where, "timeOffset");
    out.field_smoothing = read.string(record, where, "fieldSmoothing", ed_pic);
    if (out.geometry != "cartesian") read.fail(where + "geometry '" + out.geometry + "' is not cartesian");
    if (out.data_order != "C") read.fail(where + "dataOrder '" + out.data_order + "' is not C");
    // C order with axisLabels (z, y, x) is Iris's x fastest as it is; (x, y, z) (openPMD-api's
    // default) has z fastest and is turned around on reading.
    const bool z_fastest = out.axis_labels == std::vector<std::string>{"x", "y", "z"};
    if (!z_fastest && out.axis_labels != std::vector<std::string>{"z", "y", "x"})
        read.fail(where + "axisLabels are neither (z, y, x) nor (x, y, z): only 3D cartesian meshes are read");
    auto cells_of = [&](const hsize_t shape[3]) {
        return z_fastest ? Int3{int(shape[0]), int(shape[1]), int(shape[2])} : Int3{int(shape[2]), int(shape[1]), int(shape[0])};
    };

    // A record component is a dataset, or a constant: a group (or, for a scalar record, the record
    // itself) with the attributes "value" and "shape" and no data.
    const bool scalar = kind == H5I_DATASET || H5Aexists(record, "value") > 0;
    for (int c = 0; c < (scalar ? 1 : 3); ++c) {
        OpenPMDComponent component;
        component.name = scalar ? "" : kComponentNames[c];
        std::string at = scalar ? where : where + component.name + "/";
        Id object;
        if (scalar) {
            object = Id(H5Oopen(group, name.c_str(), H5P_DEFAULT), H5Oclose);
        } else {
            if (H5Lexists(record, component.name.c_str(), H5P_DEFAULT) <= 0) read.fail(at + ": component missing");
            object = Id(H5Oopen(record, component.name.c_str(), H5P_DEFAULT), H5Oclose);
        }
        if (!object.valid()) read.fail(at + ": " + hdf5_reason());
        component.unit_si = read.number(object, at, "unitSI");
        component.position = read.numbers(object, at, "position", 3);
        hsize_t shape[3] = {0, 0, 0};
        const bool constant = H5Iget_type(object) == H5I_GROUP;
        if (constant) {
            const double value = read.number(object, at, "value");
            std::vector<double> dims = read.numbers(object, at, "shape", 3);
            for (int a = 0; a < 3; ++a) {
                if (!(dims[size_t(a)] >= 1 && dims[size_t(a)] <= double(std::numeric_limits<int>::max())))
                    read.fail(at + "shape: bad dimensions");
                shape[a] = hsize_t(dims[size_t(a)]);
            }
            // Nothing in the file backs a constant's size: no more cells than a dataset component
            // has, or 2^27 (512 MiB of floats) for a record of constants alone.
            const double count = double(shape[0]) * double(shape[1]) * double(shape[2]);
            const double most = out.components.empty() ? double(1 << 27) : double(out.cells.x) * out.cells.y * out.cells.z;
            if (count > most) read.fail(at + "shape: more cells than the record can have");
            component.values.assign(size_t(count), float(value));
        } else {
            Id dataset(H5Dopen2(scalar ? group : record, scalar ? name.c_str() : component.name.c_str(), H5P_DEFAULT), H5Dclose);
            if (!dataset.valid()) read.fail(at + ": not a dataset");
            Id type(H5Dget_type(dataset), H5Tclose);
            if (!type.valid() || H5Tget_class(type) != H5T_FLOAT) read.fail(at + ": values are not floating point");
            Id space(H5Dget_space(dataset), H5Sclose);
            if (!space.valid() || H5Sget_simple_extent_type(space) != H5S_SIMPLE || H5Sget_simple_extent_ndims(space) != 3)
                read.fail(at + ": not a 3D dataset");
            H5Sget_simple_extent_dims(space, shape, nullptr);
            for (hsize_t d : shape)
                if (d < 1 || d > hsize_t(std::numeric_limits<int>::max())) read.fail(at + ": bad dimensions");
            // Before allocating: a small file may claim a huge dataset. Uncompressed data must be
            // stored whole; compressed data cannot shrink more than deflate's ~1000:1.
            double count = double(shape[0]) * double(shape[1]) * double(shape[2]);
            double stored = double(H5Dget_storage_size(dataset));
            Id plist(H5Dget_create_plist(dataset), H5Pclose);
            int filters = plist.valid() ? H5Pget_nfilters(plist) : 0;
            double type_size = double(H5Tget_size(type));
            if (count * type_size > stored * (filters > 0 ? 2048.0 : 1.0) || count > 4e9)
                read.fail(at + ": dataset holds less data than its dimensions claim");
            component.values.resize(size_t(count));
            // float32 or float64 (or any float HDF5 converts) into float.
            if (H5Dread(dataset, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, component.values.data()) < 0)
                read.fail(at + ": cannot read (" + hdf5_reason() + ")");
            if (z_fastest) {
                std::vector<float> turned(component.values.size());
                const size_t nx = shape[0], ny = shape[1], nz = shape[2];
                for (size_t i = 0; i < nx; ++i)
                    for (size_t j = 0; j < ny; ++j)
                        for (size_t k = 0; k < nz; ++k) turned[i + nx * (j + ny * k)] = component.values[(i * ny + j) * nz + k];
                component.values.swap(turned);
            }
        }
        Int3 cells = cells_of(shape);
        if (c == 0) out.cells = cells;
        if (cells.x != out.cells.x || cells.y != out.cells.y || cells.z != out.cells.z)
            read.fail(at + ": dimensions differ between components");
        out.components.push_back(std::move(component));
    }
    return out;
}

}  // namespace iris
