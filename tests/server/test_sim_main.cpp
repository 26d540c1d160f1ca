// iris-test-sim PORT NAME [WIDTH HEIGHT FPS]: the tests' stand-in simulation as a process, for the
// command-line tests (and for trying a client without a real simulation). Stops on SIGINT/SIGTERM.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "test_simulation.h"

int main(int argc, char** argv) {
    if (argc < 3 || argc == 4 || argc == 5 || argc > 6) {
        std::fprintf(stderr, "usage: iris-test-sim PORT NAME [WIDTH HEIGHT FPS]\n");
        return 2;
    }
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    int width = argc == 6 ? std::atoi(argv[3]) : 64, height = argc == 6 ? std::atoi(argv[4]) : 48;
    int fps = argc == 6 ? std::atoi(argv[5]) : 30;
    if (width < 1 || height < 1 || fps < 1) {
        std::fprintf(stderr, "iris-test-sim: bad size or rate\n");
        return 2;
    }
    iris::test::TestSimulation sim(uint16_t(std::atoi(argv[1])), argv[2], width, height, fps);
    int received = 0;
    sigwait(&signals, &received);
    sim.stop();
    return 0;
}
