// The simulation's test binary: GoogleTest under MPI. Run plainly (one rank) or under
// `mpirun -np N` (the decomposition tests); IRIS_TEST_BACKEND=cuda runs the same validation on the
// GPU and exits 77 (skipped) without one. Only rank 0 prints.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "exec/device.h"
#include "sim_test_support.h"

namespace iris::sim::test {
Backend backend() {
    const char* name = std::getenv("IRIS_TEST_BACKEND");
    return name && std::string(name) == "cuda" ? Backend::cuda : Backend::cpu;
}
bool large() {
    const char* v = std::getenv("IRIS_SIM_TEST_LARGE");
    return v && std::string(v) == "1";
}
}  // namespace iris::sim::test

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    ::testing::InitGoogleTest(&argc, argv);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    const char* name = std::getenv("IRIS_TEST_BACKEND");
    if (name && std::string(name) == "cuda" && !iris::cuda_available()) {
        if (rank == 0) std::printf("IRIS_TEST_BACKEND=cuda but no CUDA device is available: skipping\n");
        MPI_Finalize();
        return 77;
    }
    if (rank != 0) {
        auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
        delete listeners.Release(listeners.default_result_printer());
    } else {
        std::printf("backend: %s (%s)%s\n", iris::backend_name(iris::sim::test::backend()),
                    iris::device_name(iris::sim::test::backend()).c_str(), iris::sim::test::large() ? ", large sizes" : "");
    }
    int failed = RUN_ALL_TESTS();
    int any = 0;
    MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    MPI_Finalize();
    return any ? 1 : 0;
}
