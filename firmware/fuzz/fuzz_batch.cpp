// libFuzzer target: arbitrary datagrams into the can_batch_t decoder (lcm-gen's C++ type, as
// glider_fw decodes what arrives on CAN0). Decoding must fail cleanly or give a batch whose
// encoding decodes to the same encoding (a boolean byte other than 0/1 reads as true, so the
// input's own bytes need not come back).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "gg_lcm/can_batch_t.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    gg_lcm::can_batch_t b;
    const int used = b.decode(data, 0, static_cast<int>(size));
    if (used < 0) return 0;
    if (b.n_frames < 0 || static_cast<std::size_t>(b.n_frames) != b.frames.size()) std::abort();
    const int n = b.getEncodedSize();
    if (n != used) std::abort();
    std::vector<std::uint8_t> once(static_cast<std::size_t>(n)), twice(static_cast<std::size_t>(n));
    if (b.encode(once.data(), 0, n) != n) std::abort();
    gg_lcm::can_batch_t c;
    if (c.decode(once.data(), 0, n) != n || c.encode(twice.data(), 0, n) != n || once != twice) std::abort();
    return 0;
}
