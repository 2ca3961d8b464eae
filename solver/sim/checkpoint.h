// The full solver state after a frame, so that `stoke sim --resume` continues a run and writes the
// same bytes as an uninterrupted one. Two generations: DIR/checkpoint/<scene>.ckpt, the newest,
// and <scene>.prev.ckpt, the one before it. After each frame's cache the new state is written to a
// temporary, the newest is renamed to the previous and the temporary to the newest (each rename
// atomic), so a kill at any point leaves at least one whole generation. Each file ends in an
// XXH3-64 checksum of its content (solver/io/digest_trailer.h), checked before anything is restored.
#pragma once

#include <cstdint>
#include <string>

#include "solver/sim/gas_solver.h"

namespace stoke {

struct CheckpointHeader {
    int frame = 0;               // the last complete frame
    double timeSeconds = 0.0;    // the state's time
    uint64_t settingsHash = 0;   // hash of the physical settings the run used
};

std::string checkpointPath(const std::string& outDir, const std::string& sceneName);
// The previous generation beside `newestPath` (X.ckpt -> X.prev.ckpt).
std::string previousCheckpointPath(const std::string& newestPath);

// Writes the solver's state (velocity, density, temperature, pressure: pressure is the next solve's
// initial guess, so it is part of the state; fuel and flame for fire; the substep counter and the
// ember particles, and what the solver adds: liquid particles, sparse tiles). The file already at
// `path` becomes the previous generation. Throws IoError with the system's reason.
void writeCheckpoint(const std::string& path, const CheckpointHeader& header, const GasSolver& solver);

// Checks the file (present, a stoke checkpoint of this format, checksum matching) and reads its
// header. Throws IoError naming the file and what is wrong with it.
CheckpointHeader readCheckpointHeader(const std::string& path);

// The generation a resume starts from: the newest when it is whole, else the previous one, with
// `fallbackReason` saying why the newest was passed over. Throws IoError when neither is usable.
struct CheckpointChoice {
    std::string path;
    CheckpointHeader header;
    std::string fallbackReason;  // empty when the newest is used
};
CheckpointChoice chooseCheckpoint(const std::string& newestPath);

// Checks the file as readCheckpointHeader does, then restores the state into `solver`, whose grid
// must match. Throws IoError.
CheckpointHeader readCheckpoint(const std::string& path, GasSolver* solver);

}  // namespace stoke
