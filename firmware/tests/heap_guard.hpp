// Counts heap allocations of the test binary (malloc/calloc/realloc are wrapped by the linker,
// operator new goes through malloc in libstdc++).
#pragma once

namespace heap_guard {
long allocations();
}
