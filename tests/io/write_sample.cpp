// Writes one small openPMD iteration for outside readers to check (check_openpmd_h5py.py):
//   mpirun -np 2 iris_openpmd_sample DIR  ->  DIR/sample_42.h5
// E_x(i, j, k) = i + 10 j + 100 k (unitSI 2), E_y = -E_x, E_z = 0.5, rho = 1 (unitSI 1e-3),
// on 6 x 4 x 3 cells of 1, 2, 3 µm, the window moved 5 cells along y, the ranks splitting z.
#include <mpi.h>

#include <cstdio>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/openpmd.h"

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rank = 0, ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    if (argc != 2) {
        if (rank == 0) std::fprintf(stderr, "usage: iris_openpmd_sample DIR\n");
        MPI_Finalize();
        return 2;
    }
    iris::OpenPMDGrid grid;
    grid.cells = {6, 4, 3};
    grid.cell_size = {1e-6, 2e-6, 3e-6};
    grid.window_offset = {0, 5, 0};
    grid.periodic = {true, false, false};
    iris::OpenPMDIteration iteration;
    iteration.index = 42;
    iteration.dt = 1e-15;
    iteration.time = 42e-15;

    iris::Int3 lo{0, 0, rank * grid.cells.z / ranks}, hi{grid.cells.x, grid.cells.y, (rank + 1) * grid.cells.z / ranks};
    std::vector<float> ex, ey, ez, rho;
    for (int k = lo.z; k < hi.z; ++k)
        for (int j = lo.y; j < hi.y; ++j)
            for (int i = lo.x; i < hi.x; ++i) {
                ex.push_back(float(i + 10 * j + 100 * k));
                ey.push_back(-float(i + 10 * j + 100 * k));
                ez.push_back(0.5f);
                rho.push_back(1.0f);
            }
    iris::OpenPMDMesh e;
    e.name = "E";
    e.components = 3;
    e.unit_si = 2;
    e.unit_dimension = {1, 1, -3, -1, 0, 0, 0};
    e.position[0] = {0.5f, 0, 0};
    e.position[1] = {0, 0.5f, 0};
    e.position[2] = {0, 0, 0.5f};
    e.lo = lo;
    e.hi = hi;
    e.data[0] = ex.data();
    e.data[1] = ey.data();
    e.data[2] = ez.data();
    iris::OpenPMDMesh r;
    r.name = "rho";
    r.unit_si = 1e-3;
    r.unit_dimension = {-3, 0, 1, 1, 0, 0, 0};
    r.lo = lo;
    r.hi = hi;
    r.data[0] = rho.data();
    int status = 0;
    try {
        std::string path = iris::write_openpmd(MPI_COMM_WORLD, std::string(argv[1]) + "/sample_%T.h5", iteration, grid, {e, r});
        if (rank == 0) std::printf("%s\n", path.c_str());
    } catch (const iris::Error& error) {
        if (rank == 0) std::fprintf(stderr, "iris_openpmd_sample: %s\n", error.what());
        status = 1;
    }
    MPI_Finalize();
    return status;
}
