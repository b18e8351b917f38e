// A deterministic, open-loop input sequence run through the core on every target. The host and
// the Cortex-M builds print the same report, so their outputs can be compared.
#pragma once

#include <cstdint>

namespace gg::selftest {

using Print = void (*)(const char*);

struct Result {
    int failures;           // checks that failed (0: pass)
    std::uint32_t steps;
};

// `cost` is called around each step (start = true, then false) so a target can time it.
using Timer = void (*)(bool start);

// RECORDED: the open-loop sequence both targets compare; FLOWN: the same dive flown whole (its
// pitch follows the commands), whose step cost the Cortex-M image reports (selftest.cpp);
// FLOORED: FLOWN in a tail current from its start, so its glide flies the pitch floor first.
enum class Kind { RECORDED, FLOWN, FLOORED };
Result run(Print print, Timer timer, int steps, Kind kind = Kind::RECORDED);

}  // namespace gg::selftest
