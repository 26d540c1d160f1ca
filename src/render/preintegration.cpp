#include "render/preintegration.h"

#include "exec/parallel_for.h"
#include "render/raycast.h"

namespace iris {

void build_preintegration_table(Backend backend, const Vec4* transfer, int size, float segment_length, Vec4* table) {
    parallel_for(backend, "build_preintegration_table", (long long)size * size, [=] IRIS_CPU_GPU(long long entry) {
        int front = int(entry % size), back = int(entry / size);
        float v0 = float(front) / (size - 1), v1 = float(back) / (size - 1);
        // Homogeneous sub-slabs, finer where the value sweeps more of the transfer function.
        int span = front > back ? front - back : back - front;
        int steps = 16 + span;
        float h = segment_length / steps;
        float transmittance = 1.0f, tau_total = 0.0f;
        Vec3 color{0, 0, 0};
        for (int q = 0; q < steps; ++q) {
            Vec4 c = lookup_transfer(transfer, v0 + (v1 - v0) * ((q + 0.5f) / steps));
            float tau = -logf(1.0f - fminf(c.w, kOpacityCap)) * h;
            float alpha = opacity_of(tau);  // 1 - exp(-tau) would cancel for the tiny tau of fine steps
            color = color + Vec3{c.x, c.y, c.z} * (alpha * transmittance);
            transmittance *= 1.0f - alpha;
            tau_total += tau;
        }
        table[entry] = {color.x, color.y, color.z, tau_total};
    });
}

}  // namespace iris
