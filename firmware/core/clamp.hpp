// The one clamp of the guidance code (float, no std::clamp's reference semantics on the M4F).
#pragma once

namespace gg {

inline float clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }

}  // namespace gg
