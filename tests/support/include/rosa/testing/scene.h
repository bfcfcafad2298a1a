#pragma once
// Scene set-ups shared by the tests. Header-only, for tests that link rosa::scene.

#include "rosa/scene/renderer.h"

namespace rosa::testing {

// A camera without noise or ambient change: renders that isolate the geometry and optics.
inline scene::Realism noiseFree() {
    scene::Realism r;
    r.readNoiseDn = 0;
    r.electronsPerDn = 1e12;
    r.ambientChange = 0;
    return r;
}

}  // namespace rosa::testing
