// libFuzzer target: arbitrary CAN frames into the lockstep (frame decoder, CRC and counter checks,
// the tick, the retransmission path) and the guidance loop behind it. Input: records of 11 bytes
// (id low, id high, dlc, 8 data bytes). Every command must stay finite and inside its limits.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "lockstep.hpp"
#include "vehicle_params.hpp"

namespace {
std::uint32_t no_cost(bool) { return 0; }
namespace vp = gg::generated::vehicle;
void check(const gg::Outputs& o) {
    if (!std::isfinite(o.mass_cmd) || o.mass_cmd < vp::mm_r1x_min || o.mass_cmd > vp::mm_r1x_max) std::abort();
    if (!std::isfinite(o.pump_volume_cmd) || o.pump_volume_cmd < vp::pump_volume_min ||
        o.pump_volume_cmd > vp::pump_volume_max) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static gg::Config cfg;
    gg::Lockstep ls(cfg, no_cost);  // a fresh firmware per input: no state leaks between inputs
    gg::bus::CanFrame out[gg::Lockstep::max_out];
    for (std::size_t i = 0; i + 11 <= size; i += 11) {
        gg::bus::CanFrame f;
        f.id = static_cast<std::uint32_t>(data[i] | (data[i + 1] << 8)) & 0x7FFu;
        f.dlc = data[i + 2];
        for (int k = 0; k < 8; ++k) f.data[k] = data[i + 3 + k];
        const int n = ls.on_frame(f, out);
        if (n < 0 || n > gg::Lockstep::max_out) std::abort();
        if (n > 0) check(ls.outputs());
    }
    return 0;
}
