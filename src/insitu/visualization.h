// The in situ visualization plugin (the thesis's chapter 4 in Iris's parts): every `period`-th step
// from `start` each rank renders its own brick of the chosen fields where they are, the sub-images
// are composited in visibility order, and rank 0 encodes the frame and hands it to its link to
// iris-server. Rank 0 also drains the server's steering messages every cycle and broadcasts them, so
// every rank applies the same messages in the same order. While paused the simulation holds and the
// plugin keeps answering, rendering again whenever the view changes.
#pragma once

#include <memory>
#include <string>

#include "sim/plugin.h"

namespace iris::insitu {

// The plugin for the simulation's plugin host. Options (docs/SIMULATION.md,
// "Command line and output"): --insitu.period N, --insitu.start T, --insitu.serverip IP,
// --insitu.serverport PORT, --insitu.imagewidth W, --insitu.imageheight H, --insitu.name NAME,
// plus --insitu.scene FILE (the first scene), --insitu.compositor NAME, --insitu.quality Q,
// --insitu.trace DIR (a per-rank log of the steering messages applied, for tests).
std::unique_ptr<sim::Plugin> make_visualization_plugin();

}  // namespace iris::insitu
