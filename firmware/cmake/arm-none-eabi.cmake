# Cortex-M4F cross toolchain (Debian gcc-arm-none-eabi + newlib-nano).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(GG_ARCH_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${GG_ARCH_FLAGS}")
# No thread-safe static guards and no atexit registration on bare metal.
set(CMAKE_CXX_FLAGS_INIT "${GG_ARCH_FLAGS} -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${GG_ARCH_FLAGS} --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections")
# Eigen is header-only: take it from the host's include tree.
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
