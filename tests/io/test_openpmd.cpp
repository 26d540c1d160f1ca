// openPMD output under mpirun (1 and 4 ranks in ctest): every rank writes its brick, every rank
// reads the file back and checks each attribute the standard and ED-PIC require, and the values.
// Every test is collective: all ranks run the same tests in the same order.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <mpi.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/openpmd.h"

using namespace iris;

namespace {

int rank = 0, ranks = 1;
std::string directory;  // one per run: the 1- and 4-rank runs may go at the same time

// A value no two cells, components or records share, exact in float32.
float value_of(int record, int component, int i, int j, int k) {
    return float(i + 16 * j + 256 * k + 4096 * component + 16384 * record);
}

const Int3 kCells{10, 7, 5};  // unequal, so that a swapped axis cannot pass

// This rank's brick of a px x py x 1 split (uneven shares).
void brick_of(int r, Int3 cells, Int3& lo, Int3& hi) {
    int px = ranks % 2 == 0 ? 2 : 1, py = ranks / px;
    int ix = r % px, iy = r / px;
    lo = {ix * cells.x / px, iy * cells.y / py, 0};
    hi = {(ix + 1) * cells.x / px, (iy + 1) * cells.y / py, cells.z};
}

struct Fields {
    std::vector<std::vector<float>> storage;
    std::vector<OpenPMDMesh> meshes;
};

// E and B on the Yee grid, and a cell-centred density, of this rank's brick.
Fields make_fields(Int3 lo, Int3 hi) {
    Fields f;
    OpenPMDMesh e, b, n;
    e.name = "E";
    e.components = 3;
    e.unit_si = 2.5e12;
    e.unit_dimension = {1, 1, -3, -1, 0, 0, 0};
    e.position[0] = {0.5f, 0, 0};
    e.position[1] = {0, 0.5f, 0};
    e.position[2] = {0, 0, 0.5f};
    b.name = "B";
    b.components = 3;
    b.unit_si = 8e3;
    b.unit_dimension = {0, 1, -2, -1, 0, 0, 0};
    b.position[0] = {0, 0.5f, 0.5f};
    b.position[1] = {0.5f, 0, 0.5f};
    b.position[2] = {0.5f, 0.5f, 0};
    b.time_offset = 0.5e-16;
    n.name = "e_density";
    n.unit_si = 1e25;
    n.unit_dimension = {-3, 0, 0, 0, 0, 0, 0};
    f.meshes = {e, b, n};
    for (int m = 0; m < 3; ++m) {
        OpenPMDMesh& mesh = f.meshes[m];
        mesh.lo = lo;
        mesh.hi = hi;
        for (int c = 0; c < mesh.components; ++c) {
            std::vector<float> v;
            for (int k = lo.z; k < hi.z; ++k)
                for (int j = lo.y; j < hi.y; ++j)
                    for (int i = lo.x; i < hi.x; ++i) v.push_back(value_of(m, c, i, j, k));
            f.storage.push_back(std::move(v));
        }
    }
    int s = 0;
    for (auto& mesh : f.meshes)
        for (int c = 0; c < mesh.components; ++c) mesh.data[c] = f.storage[s++].data();
    return f;
}

OpenPMDGrid test_grid() {
    OpenPMDGrid grid;
    grid.cells = kCells;
    grid.cell_size = {1e-7, 2e-7, 3e-7};
    grid.window_offset = {0, 12, 0};
    grid.periodic = {true, false, true};
    return grid;
}

OpenPMDIteration test_iteration(uint64_t index) {
    OpenPMDIteration it;
    it.index = index;
    it.dt = 1e-16;
    it.time = double(index) * it.dt;
    it.current_smoothing = "Binomial";
    it.current_smoothing_parameters = "period=1;numPasses=1;compensator=false";
    return it;
}

// The message every rank threw, or "" when none did; checks that all ranks agree.
template <class F>
std::string collective_error(F write) {
    std::string error;
    try {
        write();
    } catch (const Error& e) {
        error = e.what();
    }
    int length = int(error.size()), most = 0, least = 0;
    MPI_Allreduce(&length, &most, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    MPI_Allreduce(&length, &least, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    EXPECT_EQ(most, least) << "ranks disagree about the error: '" << error << "'";
    return error;
}

std::vector<double> zyx(Vec3 p) { return {p.z, p.y, p.x}; }

TEST(OpenPMD, WritesEveryRequiredAttributeAndTheValues) {
    Int3 lo, hi;
    brick_of(rank, kCells, lo, hi);
    Fields f = make_fields(lo, hi);
    std::string path = write_openpmd(MPI_COMM_WORLD, directory + "/simData_%T.h5", test_iteration(300), test_grid(),
                                     f.meshes);
    EXPECT_EQ(path, directory + "/simData_300.h5");
    EXPECT_FALSE(std::filesystem::exists(path + ".part"));

    for (int m = 0; m < 3; ++m) {
        const OpenPMDMesh& mesh = f.meshes[m];
        OpenPMDMeshData d = read_openpmd_mesh(path, mesh.name);
        // The file.
        EXPECT_EQ(d.openpmd, "1.1.0");
        EXPECT_EQ(d.openpmd_extension, 1u);
        EXPECT_EQ(d.base_path, "/data/%T/");
        EXPECT_EQ(d.meshes_path, "meshes/");
        EXPECT_EQ(d.particles_path, "particles/");
        EXPECT_EQ(d.iteration_encoding, "fileBased");
        EXPECT_EQ(d.iteration_format, "simData_%T.h5");
        EXPECT_EQ(d.software, "Iris");
        EXPECT_FALSE(d.software_version.empty());
        EXPECT_EQ(d.date.size(), std::string("2024-01-31 12:00:00 +0000").size()) << d.date;
        // The iteration.
        EXPECT_EQ(d.iteration, 300u);
        EXPECT_DOUBLE_EQ(d.time, 3e-14);
        EXPECT_DOUBLE_EQ(d.dt, 1e-16);
        EXPECT_EQ(d.time_unit_si, 1.0);
        // The meshes group (ED-PIC), z then y then x, lower side first.
        EXPECT_EQ(d.field_solver, "Yee");
        EXPECT_EQ(d.field_boundary,
                  (std::vector<std::string>{"periodic", "periodic", "open", "open", "periodic", "periodic"}));
        EXPECT_EQ(d.particle_boundary,
                  (std::vector<std::string>{"periodic", "periodic", "absorbing", "absorbing", "periodic", "periodic"}));
        EXPECT_EQ(d.current_smoothing, "Binomial");
        EXPECT_EQ(d.charge_correction, "none");
        // The record, per-axis lists slowest first.
        EXPECT_EQ(d.geometry, "cartesian");
        EXPECT_EQ(d.data_order, "C");
        EXPECT_EQ(d.axis_labels, (std::vector<std::string>{"z", "y", "x"}));
        EXPECT_EQ(d.grid_spacing, (std::vector<double>{3e-7, 2e-7, 1e-7}));
        EXPECT_EQ(d.grid_global_offset, (std::vector<double>{0, 12 * 2e-7, 0}));
        EXPECT_EQ(d.grid_unit_si, 1.0);
        for (int p = 0; p < 7; ++p) EXPECT_EQ(d.unit_dimension[p], mesh.unit_dimension[p]) << mesh.name << " " << p;
        EXPECT_EQ(d.time_offset, mesh.time_offset);
        EXPECT_EQ(d.field_smoothing, "none");
        EXPECT_EQ(d.cells.x, kCells.x);
        EXPECT_EQ(d.cells.y, kCells.y);
        EXPECT_EQ(d.cells.z, kCells.z);
        ASSERT_EQ(int(d.components.size()), mesh.components);
        for (int c = 0; c < mesh.components; ++c) {
            const OpenPMDComponent& comp = d.components[c];
            EXPECT_EQ(comp.name, mesh.components == 1 ? "" : std::string(1, "xyz"[c]));
            EXPECT_EQ(comp.unit_si, mesh.unit_si);
            EXPECT_EQ(comp.position, zyx(mesh.position[c])) << mesh.name << " component " << c;
            ASSERT_EQ(comp.values.size(), size_t(kCells.x) * kCells.y * kCells.z);
            int wrong = 0;
            for (int k = 0; k < kCells.z; ++k)
                for (int j = 0; j < kCells.y; ++j)
                    for (int i = 0; i < kCells.x; ++i)
                        wrong += comp.values[i + size_t(kCells.x) * (j + size_t(kCells.y) * k)] != value_of(m, c, i, j, k);
            EXPECT_EQ(wrong, 0) << mesh.name << " component " << c;
        }
    }
    MPI_Barrier(MPI_COMM_WORLD);
}

TEST(OpenPMD, OneFilePerIteration) {
    Int3 lo, hi;
    brick_of(rank, kCells, lo, hi);
    Fields f = make_fields(lo, hi);
    for (uint64_t step : {0ull, 10ull, 12345678901ull})
        write_openpmd(MPI_COMM_WORLD, directory + "/series_%T.h5", test_iteration(step), test_grid(), f.meshes);
    OpenPMDMeshData d = read_openpmd_mesh(directory + "/series_12345678901.h5", "e_density");
    EXPECT_EQ(d.iteration, 12345678901ull);
    EXPECT_EQ(read_openpmd_mesh(directory + "/series_10.h5", "B").iteration, 10u);
    MPI_Barrier(MPI_COMM_WORLD);
}

TEST(OpenPMD, EmptyBricksAndUnevenShares) {
    // The last rank owns nothing; the others split x unevenly.
    int owners = std::max(1, ranks - 1);
    Int3 lo{0, 0, 0}, hi{0, 0, 0};
    if (rank < owners) {
        lo = {rank * kCells.x / owners, 0, 0};
        hi = {(rank + 1) * kCells.x / owners, kCells.y, kCells.z};
    }
    Fields f = make_fields(lo, hi);
    std::string path = write_openpmd(MPI_COMM_WORLD, directory + "/empty_%T.h5", test_iteration(1), test_grid(), f.meshes);
    OpenPMDMeshData d = read_openpmd_mesh(path, "E");
    EXPECT_EQ(d.components[2].values[3 + size_t(kCells.x) * (4 + size_t(kCells.y) * 2)], value_of(0, 2, 3, 4, 2));
    MPI_Barrier(MPI_COMM_WORLD);
}

TEST(OpenPMD, BadBricksFailOnEveryRankAlike) {
    Int3 lo, hi;
    brick_of(rank, kCells, lo, hi);
    std::string pattern = directory + "/bad_%T.h5";
    {
        Fields f = make_fields(lo, hi);  // a gap: rank 0's brick one cell short
        if (rank == 0) f.meshes[1].hi.x -= 1;
        std::string e = collective_error([&] { write_openpmd(MPI_COMM_WORLD, pattern, test_iteration(1), test_grid(), f.meshes); });
        EXPECT_NE(e.find("record B"), std::string::npos) << e;
        EXPECT_NE(e.find("cover"), std::string::npos) << e;
    }
    if (ranks > 1) {
        Fields f = make_fields(lo, hi);  // an overlap: rank 1 reaches into rank 0
        if (rank == 1) f.meshes[0].lo = {0, 0, 0};
        std::string e = collective_error([&] { write_openpmd(MPI_COMM_WORLD, pattern, test_iteration(1), test_grid(), f.meshes); });
        EXPECT_NE(e.find("overlaps rank 0"), std::string::npos) << e;

        Fields g = make_fields(lo, hi);  // the records disagree
        if (rank == ranks - 1) g.meshes[2].name = "i_density";
        e = collective_error([&] { write_openpmd(MPI_COMM_WORLD, pattern, test_iteration(1), test_grid(), g.meshes); });
        EXPECT_NE(e.find("differs from rank 0"), std::string::npos) << e;

        Fields h = make_fields(lo, hi);  // a record fewer
        if (rank == 1) h.meshes.pop_back();
        e = collective_error([&] { write_openpmd(MPI_COMM_WORLD, pattern, test_iteration(1), test_grid(), h.meshes); });
        EXPECT_NE(e.find("different numbers of records"), std::string::npos) << e;
    }
    {
        Fields f = make_fields(lo, hi);  // outside the grid
        f.meshes[0].hi.z = kCells.z + 1;
        std::string e = collective_error([&] { write_openpmd(MPI_COMM_WORLD, pattern, test_iteration(1), test_grid(), f.meshes); });
        EXPECT_NE(e.find("not inside the grid"), std::string::npos) << e;
    }
    {
        Fields f = make_fields(lo, hi);
        f.meshes[0].position[0] = {1.0f, 0, 0};
        std::string e = collective_error([&] { write_openpmd(MPI_COMM_WORLD, pattern, test_iteration(1), test_grid(), f.meshes); });
        EXPECT_NE(e.find("position"), std::string::npos) << e;
    }
    EXPECT_FALSE(std::filesystem::exists(directory + "/bad_1.h5"));
    EXPECT_FALSE(std::filesystem::exists(directory + "/bad_1.h5.part"));
    MPI_Barrier(MPI_COMM_WORLD);
}

TEST(OpenPMD, UnwritablePlacesFailOnEveryRankAlike) {
    Int3 lo, hi;
    brick_of(rank, kCells, lo, hi);
    Fields f = make_fields(lo, hi);
    std::string e = collective_error(
        [&] { write_openpmd(MPI_COMM_WORLD, directory + "/no/such/dir/f_%T.h5", test_iteration(2), test_grid(), f.meshes); });
    EXPECT_NE(e.find("f_2.h5: cannot create"), std::string::npos) << e;
    e = collective_error([&] { write_openpmd(MPI_COMM_WORLD, directory + "/nopattern.h5", test_iteration(2), test_grid(), f.meshes); });
    EXPECT_NE(e.find("%T"), std::string::npos) << e;
    MPI_Barrier(MPI_COMM_WORLD);
}

// Edits a written file the way another tool might (rank 0), then every rank reads it.
template <class F>
void edit(const std::string& path, F change) {
    MPI_Barrier(MPI_COMM_WORLD);  // nobody still reading the previous version
    if (rank == 0) {
        hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
        ASSERT_GE(file, 0);
        change(file);
        H5Fclose(file);
    }
    MPI_Barrier(MPI_COMM_WORLD);
}

std::string read_error(const std::string& path, const std::string& name) {
    try {
        read_openpmd_mesh(path, name);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(OpenPMD, ReaderNamesWhatIsMissingOrMalformed) {
    Int3 lo, hi;
    brick_of(rank, kCells, lo, hi);
    Fields f = make_fields(lo, hi);
    std::string path = write_openpmd(MPI_COMM_WORLD, directory + "/edit_%T.h5", test_iteration(7), test_grid(), f.meshes);

    EXPECT_NE(read_error(path, "J").find("/data/7/meshes/J: no such record"), std::string::npos);
    EXPECT_NE(read_error(path, "../E").find("not a word"), std::string::npos);
    EXPECT_NE(read_error(directory + "/missing.h5", "E").find("cannot open as HDF5"), std::string::npos);
    std::string text = directory + "/text_" + std::to_string(rank) + ".h5";
    std::ofstream(text) << "not an HDF5 file\n";
    EXPECT_NE(read_error(text, "E").find("cannot open as HDF5"), std::string::npos);

    // A variable-length string (as h5py writes one) reads like a fixed-length one.
    edit(path, [](hid_t file) {
        hid_t record = H5Oopen(file, "/data/7/meshes/E", H5P_DEFAULT);
        H5Adelete(record, "geometry");
        hid_t type = H5Tcopy(H5T_C_S1);
        H5Tset_size(type, H5T_VARIABLE);
        hid_t space = H5Screate(H5S_SCALAR);
        hid_t a = H5Acreate2(record, "geometry", type, space, H5P_DEFAULT, H5P_DEFAULT);
        const char* value = "cartesian";
        H5Awrite(a, type, &value);
        H5Aclose(a), H5Sclose(space), H5Tclose(type), H5Oclose(record);
    });
    EXPECT_EQ(read_openpmd_mesh(path, "E").geometry, "cartesian");

    edit(path, [](hid_t file) { H5Adelete_by_name(file, "/data/7/meshes/E/y", "unitSI", H5P_DEFAULT); });
    EXPECT_NE(read_error(path, "E").find("/data/7/meshes/E/y/unitSI: required attribute missing"), std::string::npos)
        << read_error(path, "E");

    edit(path, [](hid_t file) {  // a string where a number belongs
        H5Adelete_by_name(file, "/data/7/meshes/e_density", "gridSpacing", H5P_DEFAULT);
        hid_t record = H5Oopen(file, "/data/7/meshes/e_density", H5P_DEFAULT);
        hid_t type = H5Tcopy(H5T_C_S1);
        H5Tset_size(type, 4);
        hid_t space = H5Screate(H5S_SCALAR);
        hid_t a = H5Acreate2(record, "gridSpacing", type, space, H5P_DEFAULT, H5P_DEFAULT);
        H5Awrite(a, type, "1e-7");
        H5Aclose(a), H5Sclose(space), H5Tclose(type), H5Oclose(record);
    });
    EXPECT_NE(read_error(path, "e_density").find("gridSpacing: must be a number"), std::string::npos)
        << read_error(path, "e_density");
    MPI_Barrier(MPI_COMM_WORLD);
}

// Prints other ranks' failures, tagged with the rank (rank 0 keeps GoogleTest's own printer).
class RankFailures : public testing::EmptyTestEventListener {
    void OnTestPartResult(const testing::TestPartResult& result) override {
        if (result.failed())
            std::printf("rank %d: %s:%d: %s\n", rank, result.file_name() ? result.file_name() : "?",
                        result.line_number(), result.summary());
    }
};

}  // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    testing::InitGoogleTest(&argc, argv);
    if (rank != 0) {
        auto& listeners = testing::UnitTest::GetInstance()->listeners();
        delete listeners.Release(listeners.default_result_printer());
        listeners.Append(new RankFailures);
    }
    long long id = getpid();
    MPI_Bcast(&id, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
    directory = testing::TempDir() + "iris_openpmd_" + std::to_string(ranks) + "_" + std::to_string(id);
    if (rank == 0) std::filesystem::create_directories(directory);
    MPI_Barrier(MPI_COMM_WORLD);
    int failed = RUN_ALL_TESTS();
    int any = 0;
    MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    if (rank == 0 && !any) std::filesystem::remove_all(directory);
    MPI_Finalize();
    return any;
}
