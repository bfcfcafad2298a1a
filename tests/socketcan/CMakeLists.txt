# The SocketCAN track drive over a fake bus (socketpair) and, where the kernel has it, vcan.
rosa_test(NAME socketcan SOURCES socketcan_test.cpp LINK rosa::mobility LABELS mobility)
