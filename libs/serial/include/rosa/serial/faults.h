#pragma once
// Faults a device simulator can inject at the wire, the same set for every simulator
// (`--fault` on `rosa ptu-sim` and `rosa marker-sim`).

#include <chrono>
#include <string>

namespace rosa::serial {

struct FaultPlan {
    std::string junkAtStart;                 // sent once before anything else
    std::chrono::milliseconds slowReply{0};  // extra delay before each reply
    bool splitReply = false;                 // each reply sent in two writes, a pause between
    int dropByteEvery = 0;                   // drop every Nth byte sent (0: never)
};

// Parses "junk", "slow=MS", "split", "drop=N" (comma-separated, or repeated options).
// Throws std::invalid_argument naming the unknown word or bad number.
FaultPlan parseFaults(const std::string& spec);

}  // namespace rosa::serial
