# The SIL executable lands with the host platform (LCM / SocketCAN ports).
