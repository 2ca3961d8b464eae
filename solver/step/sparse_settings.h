// The sparse domain's settings (scene key domain.sparse, docs/scenes.md): the tile size and which
// tiles count as active. Read by the tile activity model (tile_activity.h).
#pragma once

namespace stoke {

struct SparseSettings {
    bool enabled = false;
    int tile = 8;                       // cells along each side of a tile: 8 or 16
    int padding = 1;                    // tiles switched on around each active one
    float threshold = 1e-4f;            // density, fuel or flame above this is active
    float thresholdTemperatureK = 1.f;  // a temperature further than this from ambient is active
    float thresholdSpeed = 0.01f;       // m/s: a face speed above this is active
};

}  // namespace stoke
