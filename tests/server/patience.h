// The one wall-clock constant of the C++ tests of the message layer, the server and the plugin.
#pragma once

#include <chrono>

namespace iris::test {

// How long a test waits for something that must happen (a message, a connection, a state, a call
// returning) before it calls that a failure. A cut-off that turns a hang into a failure, not a speed
// bound: a passing test never waits it out, and everything waited for takes well under a second
// even under ThreadSanitizer beside a CPU hog on two cores, so only what never happens reaches it.
// (Windows in which something must NOT happen are short and named where they are used: a slow
// machine makes them see less, never fail a correct build.)
inline constexpr std::chrono::milliseconds kPatience{30000};

}  // namespace iris::test
