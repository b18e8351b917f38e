#include "mission.hpp"

namespace gg {

const char* mode_name(Mode m) {
    const auto i = static_cast<unsigned>(m);
    return i < static_cast<unsigned>(mode_count) ? spec::mode_names[i] : "?";
}

const char* reason_name(Reason r) {
    const auto i = static_cast<unsigned>(r);
    return i < static_cast<unsigned>(reason_count) ? spec::reason_texts[i] : "?";
}

}  // namespace gg
