// Host twin of the Cortex-M self-test: the same sequence and report, on stdout.
#include <cstdio>

#include "selftest.hpp"

int main() {
    const auto r = gg::selftest::run([](const char* s) { std::fputs(s, stdout); }, [](bool) {}, 12000);
    return r.failures;
}
