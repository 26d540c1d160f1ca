// The decomposition of the global grid into one brick per MPI rank (-d PX PY PZ), and the
// exchanges between neighbouring bricks: guard cells of grid arrays (copied from the owner, or
// added into the owner for deposited currents) and particles that leave a brick.
#pragma once

#include <cstdint>

#include <mpi.h>

#include <vector>

#include "exec/device.h"
#include "sim/layout.h"

namespace iris::sim {

// One particle as it travels between bricks or comes from the host: its window cell, the offset
// inside it (species.h), momentum u = γβ and weighting.
struct PackedParticle {
    int32_t cell[3];
    float offset[3];
    float u[3];
    float w;
};

class Domain {
public:
    // Splits `cells` over `dims` ranks (remainders to the first ranks). Collective over `comm`.
    Domain(MPI_Comm comm, Int3 dims, Int3 cells, const bool periodic[3], int guard, Backend backend);
    ~Domain();
    Domain(const Domain&) = delete;
    Domain& operator=(const Domain&) = delete;

    const Layout& layout() const { return layout_; }
    MPI_Comm comm() const { return comm_; }
    int rank() const { return rank_; }
    Int3 dims() const { return dims_; }
    Int3 coords() const { return coords_; }
    Int3 global_cells() const { return global_; }
    bool periodic(int axis) const { return periodic_[axis]; }
    Backend backend() const { return backend_; }
    // The neighbour's rank on `side` (0 low, 1 high) of `axis`, or -1 past an open boundary.
    int neighbor(int axis, int side) const { return neighbor_[axis][side]; }
    // Whether this brick touches the global low/high boundary of an axis.
    bool at_boundary(int axis, int side) const {
        return side == 0 ? coords_[axis] == 0 : coords_[axis] == dims_[axis] - 1;
    }

    // Copies owned cells into the neighbours' guards (`n` arrays of `components` components each);
    // guards past an open boundary become zero. Afterwards every guard cell, edges and corners
    // included, holds its owner's value.
    void fill_guards(float* const* fields, int n, int components = 3);
    // Adds guard cells into the owners' cells and zeroes the guards (currents, densities).
    void add_guards(float* const* fields, int n, int components = 3);

    // Sends `send[side]` to the neighbour on each side of `axis` and returns what they sent,
    // concatenated (low then high). Host memory. Collective along the axis.
    std::vector<PackedParticle> exchange_particles(int axis, const std::vector<PackedParticle> send[2]);

    // Sums over all ranks (host values).
    double sum(double v) const;
    double max(double v) const;
    void sum(double* values, int n) const;

private:
    void exchange_axis(float* const* fields, int n, int components, int axis, bool add);
    Backend backend_;
    MPI_Comm comm_ = MPI_COMM_NULL;
    MPI_Datatype particle_type_ = MPI_DATATYPE_NULL;  // one PackedParticle, committed once
    int rank_ = 0;
    Int3 dims_, coords_, global_;
    bool periodic_[3];
    int neighbor_[3][2];
    Layout layout_;
    Buffer<float> pack_[2], unpack_[2];
    std::vector<float> host_send_[2], host_recv_[2];
};

}  // namespace iris::sim
