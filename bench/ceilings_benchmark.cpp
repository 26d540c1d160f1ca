// Measured ceilings: what a frame's bytes are compared against (docs/PERFORMANCE.md's floors). Each
// figure is the best of a few transfers, as a ceiling should be.
#include "bench/ceilings_benchmark.h"

#include <arpa/inet.h>
#include <mpi.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

#include "bench/results.h"
#include "core/error.h"

namespace iris {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Best of `tries` of a timed transfer, as bytes per second.
template <typename Transfer>
double best_rate(double bytes, int tries, Transfer transfer) {
    double best = 0;
    for (int i = 0; i < tries + 1; ++i) {
        auto t = Clock::now();
        transfer();
        double s = seconds_since(t);
        if (i > 0) best = std::max(best, bytes / s);  // the first touches the pages
    }
    return best;
}

// Host memory copy over all hardware threads (what the host compositor's passes can reach).
void parallel_copy(uint8_t* to, const uint8_t* from, size_t bytes) {
    unsigned n = std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::thread> threads;
    size_t chunk = (bytes + n - 1) / n;
    for (unsigned i = 0; i < n; ++i) {
        size_t begin = std::min(bytes, i * chunk), end = std::min(bytes, begin + chunk);
        threads.emplace_back([=] { std::memcpy(to + begin, from + begin, end - begin); });
    }
    for (auto& t : threads) t.join();
}

// One TCP stream over 127.0.0.1 (the path from the simulation's rank 0 to iris-server and on to a
// local viewer), bytes per second.
double loopback_rate(size_t bytes) {
    int listener = socket(AF_INET, SOCK_STREAM, 0);
    if (listener < 0) throw Error("ceilings: socket() failed");
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof address;
    if (bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 || listen(listener, 1) != 0 ||
        getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
        close(listener);
        throw Error("ceilings: cannot listen on loopback");
    }
    std::thread reader([&] {
        int peer = accept(listener, nullptr, nullptr);
        std::vector<char> buffer(1 << 20);
        for (ssize_t n; peer >= 0 && (n = read(peer, buffer.data(), buffer.size())) > 0;) {
        }
        if (peer >= 0) close(peer);
    });
    int sender = socket(AF_INET, SOCK_STREAM, 0);
    double rate = 0;
    if (sender >= 0 && connect(sender, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0) {
        std::vector<char> block(1 << 20, 1);
        auto t = Clock::now();
        size_t sent = 0;
        while (sent < bytes) {
            ssize_t n = write(sender, block.data(), std::min(block.size(), bytes - sent));
            if (n <= 0) break;
            sent += size_t(n);
        }
        shutdown(sender, SHUT_WR);
        close(sender);
        sender = -1;
        reader.join();  // the last byte read
        rate = double(sent) / seconds_since(t);
    } else {
        if (sender >= 0) close(sender);
        // Unblock the reader's accept.
        shutdown(listener, SHUT_RDWR);
        reader.join();
    }
    close(listener);
    return rate;
}

}  // namespace

int ceilings_benchmark(Backend backend, bool quick) {
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    const size_t bytes = quick ? (size_t(32) << 20) : (size_t(512) << 20);
    const int tries = quick ? 2 : 4;
    nlohmann::json record = {{"part", "ceilings"}, {"backend", backend_name(backend)}, {"ranks", size}};

    // MPI between ranks 0 and 1 first, while the others wait: a ping-pong of one large message.
    double mpi_rate = 0;
    if (size >= 2) {
        size_t message = bytes / 4;
        std::vector<uint8_t> buffer(message, 1);
        MPI_Barrier(MPI_COMM_WORLD);
        if (rank < 2) {
            MPI_Comm pair;
            MPI_Comm_split(MPI_COMM_WORLD, 0, rank, &pair);
            mpi_rate = best_rate(2.0 * double(message), tries, [&] {
                if (rank == 0) {
                    MPI_Send(buffer.data(), int(message), MPI_BYTE, 1, 0, pair);
                    MPI_Recv(buffer.data(), int(message), MPI_BYTE, 1, 0, pair, MPI_STATUS_IGNORE);
                } else {
                    MPI_Recv(buffer.data(), int(message), MPI_BYTE, 0, 0, pair, MPI_STATUS_IGNORE);
                    MPI_Send(buffer.data(), int(message), MPI_BYTE, 0, 0, pair);
                }
            });
            MPI_Comm_free(&pair);
        } else {
            MPI_Comm none;
            MPI_Comm_split(MPI_COMM_WORLD, MPI_UNDEFINED, rank, &none);
        }
        MPI_Barrier(MPI_COMM_WORLD);
    }
    if (rank != 0) return 0;
    if (size >= 2) record["mpi_gbs"] = mpi_rate * 1e-9;

    DeviceInfo info = device_info(backend);
    record["device"] = info.name;
    record["multiprocessors"] = info.multiprocessors;
    record["clock_mhz"] = info.clock_mhz;
    record["memory_clock_mhz"] = info.memory_clock_mhz;
    record["memory_bus_bits"] = info.memory_bus_bits;
    record["memory_bytes"] = double(info.memory_bytes);
    DeviceInfo host = device_info(Backend::cpu);
    record["cpu"] = host.name;
    record["cpu_threads"] = host.multiprocessors;

    std::vector<uint8_t> a(bytes, 1), b(bytes, 2);
    // Read and write: a copy moves twice its size through memory.
    record["host_copy_gbs"] = best_rate(2.0 * double(bytes), tries, [&] { parallel_copy(b.data(), a.data(), bytes); }) * 1e-9;
    if (backend == Backend::cuda) {
        Buffer<uint8_t> from(backend, bytes), to(backend, bytes);
        from.zero();
        record["device_copy_gbs"] = best_rate(2.0 * double(bytes), tries, [&] {
            detail::copy(backend, to.data(), backend, from.data(), bytes);
            synchronize(backend);
        }) * 1e-9;
        PinnedBytes pinned(backend);
        pinned.reserve(bytes);
        std::memset(pinned.data(), 1, bytes);
        record["host_to_device_gbs"] = best_rate(double(bytes), tries, [&] {
            detail::copy(backend, to.data(), Backend::cpu, pinned.data(), bytes);
            synchronize(backend);
        }) * 1e-9;
        record["device_to_host_gbs"] = best_rate(double(bytes), tries, [&] {
            detail::copy(Backend::cpu, pinned.data(), backend, to.data(), bytes);
            synchronize(backend);
        }) * 1e-9;
    }
    record["loopback_gbs"] = loopback_rate(quick ? bytes : 4 * bytes) * 1e-9;
    write_result(record);
    std::printf("# iris-bench ceilings: %s\n", record.dump().c_str());
    return 0;
}

}  // namespace iris
