// iris-sim: the 3D electromagnetic PIC simulation (docs/SIMULATION.md). A thin main: the plugins
// it hosts are listed here, one factory each.
#include "insitu/visualization.h"
#include "sim/plugin_host.h"

int main(int argc, char** argv) {
    std::vector<iris::sim::PluginFactory> plugins{iris::insitu::make_visualization_plugin};
    return iris::sim::run_iris_sim(argc, argv, plugins);
}
