// `stoke bench`: option parsing; the benchmark itself is in bench.cpp.
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/bench.h"
#include "app/backend.h"
#include "app/commands.h"
#include "solver/core/errors.h"

namespace stoke {
namespace {

std::vector<int> parseIntList(const std::string& text, const char* flag)
{
    std::vector<int> out;
    size_t pos = 0;
    while (pos <= text.size()) {
        const size_t comma = std::min(text.find(',', pos), text.size());
        const std::string item = text.substr(pos, comma - pos);
        size_t used = 0;
        int v = 0;
        try {
            v = std::stoi(item, &used);
        } catch (const std::logic_error&) {
            used = 0;
        }
        if (used == 0 || used != item.size() || v < 8)
            throw UsageError(std::string(flag) + ": expected a comma-separated list of integers >= 8, got \"" + text +
                             "\"");
        out.push_back(v);
        pos = comma + 1;
    }
    return out;
}


// A comma-separated list, each entry checked against `allowed` (UsageError naming the flag).
std::vector<std::string> parseList(const std::string& text, const char* flag, const std::vector<std::string>& allowed)
{
    std::vector<std::string> out;
    for (size_t p = 0; p <= text.size();) {
        const size_t c = std::min(text.find(',', p), text.size());
        out.push_back(text.substr(p, c - p));
        if (std::find(allowed.begin(), allowed.end(), out.back()) == allowed.end())
            throw UsageError(std::string(flag) + ": \"" + out.back() +
                             "\" is not available in this build (available: " + commaList(allowed) + ")");
        p = c + 1;
    }
    return out;
}

struct BenchArgs {
    BenchOptions options;
    std::string resolutions = "64,128", backends = "cpu", kinds = "smoke,fire";
};

}  // namespace

Command addBenchCommand(CLI::App& parent)
{
    auto a = std::make_shared<BenchArgs>();
    CLI::App* c = parent.add_subcommand(
        "bench", "Time the standard smoke, fire and liquid steps per stage beside a STREAM triad");
    CLI::Option* res =
        c->add_option(
             "--res", a->resolutions,
             "Cubic resolutions, comma-separated (--sparse: the plume's width; --sparse and --upres default to 128)")
            ->capture_default_str();
    c->add_option("--backend", a->backends,
                  "Backends, comma-separated, from: " + commaList(availableBackends()) +
                      " (with cpu and another, their ratio also comes from paired steps, one of each in turn)")
        ->capture_default_str();
    c->add_option("--device", a->options.device, "OpenCL device index, as `stoke devices` lists them")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    c->add_option("--kind", a->kinds,
                  "Standard steps to time, comma-separated: smoke, fire, liquid (a dam break, res x res/2 x res/2 "
                  "cells; ignored with --scene)")
        ->capture_default_str();
    c->add_option("--particles", a->options.particles, "Embers in the particle-advance run (0 skips it)")
        ->capture_default_str();
    c->add_option("--steps", a->options.steps, "Timed steps per run (after warm-up)")->capture_default_str()
        ->check(CLI::PositiveNumber);
    c->add_option("--warmup", a->options.warmupSteps, "Untimed steps before timing")->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    c->add_option("--scene", a->options.scenePath, "Benchmark this scene's step instead (resampled to each --res)");
    c->add_option("--json", a->options.jsonPath, "Also write the results as JSON to this file");
    c->add_option("--collider-mesh", a->options.colliderMesh,
                  "glTF character for the collider run (pose, distance field, voxelisation per substep); \"\" skips it")
        ->capture_default_str();
    c->add_option("--collider-clip", a->options.colliderClip, "Its animation clip")->capture_default_str();
    c->add_flag("--sparse", a->options.sparse,
                "Time the sparse domain against the dense grid on one state instead: a tall plume (width x 4 width x "
                "width), or --scene's file on the sparse domain, grown until --sparse-fraction of its tiles is active");
    c->add_option("--sparse-fraction", a->options.sparseFraction, "Active fraction of the tiles to grow --sparse to")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    c->add_option("--sparse-frames", a->options.sparseMaxFrames, "The most frames --sparse grows for")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    c->add_flag("--upres", a->options.upres,
                "Time the up-res stage instead: the standard smoke step with gas.upres, grown --upres-frames frames, "
                "against its coarse step and the dense smoke step at the fine resolution, in the same run");
    c->add_option("--upres-factor", a->options.upresFactor, "The up-res factor of --upres")
        ->capture_default_str()
        ->check(CLI::Range(2, 4));
    c->add_option("--upres-frames", a->options.upresFrames, "Frames --upres grows its state for before timing")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    c->add_flag("-q,--quiet", a->options.quiet, "No progress output");
    return {c, [a, res] {
                if ((a->options.sparse || a->options.upres) && res->count() == 0) a->resolutions = "128";
                if (a->options.sparse && a->options.upres) throw UsageError("--sparse and --upres: one case a run");
                a->options.resolutions = parseIntList(a->resolutions, "--res");
                a->options.backends = parseList(a->backends, "--backend", availableBackends());
                a->options.kinds = parseList(a->kinds, "--kind", {"smoke", "fire", "liquid"});
                return runBench(a->options);
            }};
}

}  // namespace stoke
