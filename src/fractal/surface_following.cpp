// Pass 2 of the volume builder: surface following from the outside
// (surface_following.h).
//
// The candidates (culling.cpp) that touch (by a face) a culled leaf or the edge of
// the lattice are the seeds; a wave of leaves is evaluated in parallel, and every
// evaluated leaf adds to the next wave those of its 26 neighbours (among the
// candidates) whose shared face, edge or corner holds a voxel above −band: the region
// above −band, 26-connected, can only continue there. Candidates that no wave
// reaches lie behind a closed layer of wholly inside leaves and are never
// evaluated; grid_assembly.cpp makes them interior tiles. (A band component enclosed
// by interior on every side, a pocket of escaping points inside the set that
// reaches infinity only through the fourth dimension, would be missed; the culled
// == dense tests found none.) A candidate whose centre lies outside the set is a
// seed too (LeafLattice::Seed).
//
// The next wave is collected serially in the order of the current one, so the
// order of the waves, and of the leaves in the tree, depends only on the parameters.

#include "fractal/surface_following.h"

#include "util/interrupt.h"

#include "util/parallel.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>

namespace hamilton::fractal::detail {

namespace {

/// The first wave: the Seed leaves and the candidates that touch (by a face) a
/// culled leaf or the edge of the lattice (every candidate when ctx.dense), in
/// lattice order; marks them Visited.
std::vector<size_t> seeds(const BuildContext& ctx, LeafLattice& lattice)
{
    std::vector<size_t> wave;
    for (int i = 0; i < lattice.nx; ++i)
        for (int j = 0; j < lattice.ny; ++j)
            for (int k = 0; k < lattice.nz; ++k) {
                const size_t idx = lattice.index(i, j, k);
                if (lattice.state[idx] == LeafLattice::Seed) {
                    wave.push_back(idx);
                    continue;
                }
                if (lattice.state[idx] != LeafLattice::Candidate) continue;
                bool seed = ctx.dense;
                const int nbr[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
                for (int n = 0; n < 6 && !seed; ++n) {
                    const int a = i + nbr[n][0], b = j + nbr[n][1], c = k + nbr[n][2];
                    seed = !lattice.contains(a, b, c) ||
                           lattice.state[lattice.index(a, b, c)] == LeafLattice::Culled;
                }
                if (seed) wave.push_back(idx);
            }
    for (size_t idx : wave) lattice.state[idx] = LeafLattice::Visited;
    return wave;
}

/// Evaluates the leaves of `wave` (lattice indices) in parallel; result w is leaf wave[w].
std::vector<LeafResult> evaluateWave(const BuildContext& ctx, const LeafLattice& lattice,
                                     const std::vector<size_t>& wave)
{
    std::vector<LeafResult> results(wave.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, wave.size(), 4), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t w = r.begin(); w != r.end(); ++w) {
            checkInterrupt(ctx.interrupter);
            const openvdb::Coord p = lattice.position(wave[w]);
            results[w] = evaluateLeaf(ctx, lattice.leafOrigin(p.x(), p.y(), p.z()));
        }
    });
    return results;
}

/// The next wave: the candidates among the neighbours that each leaf of `wave`
/// continues into, in the order of `wave` and of the neighbour bits; marks them Visited.
std::vector<size_t> nextWave(LeafLattice& lattice, const std::vector<size_t>& wave,
                             const std::vector<LeafResult>& results)
{
    std::vector<size_t> next;
    for (size_t w = 0; w < wave.size(); ++w) {
        const uint32_t neighbours = results[w].neighbours;
        if (!neighbours) continue;
        const openvdb::Coord p = lattice.position(wave[w]);
        const int i = p.x(), j = p.y(), k = p.z();
        for (int d = 0; d < 27; ++d) {
            if (!(neighbours & (uint32_t(1) << d))) continue;
            const int a = i + d / 9 - 1, b = j + (d / 3) % 3 - 1, c = k + d % 3 - 1;
            if (!lattice.contains(a, b, c)) continue;
            uint8_t& st = lattice.state[lattice.index(a, b, c)];
            if (st != LeafLattice::Candidate) continue;
            st = LeafLattice::Visited;
            next.push_back(lattice.index(a, b, c));
        }
    }
    return next;
}

} // namespace

std::vector<LeafResult> followSurface(const BuildContext& ctx, LeafLattice& lattice)
{
    // Every evaluated leaf, in wave order. Each leaf is evaluated at most once, so
    // the leaves that are not culled bound the count: reserved once, the vector never
    // moves its results (growing it by doubling copied them, and faulted in each new
    // copy, on one thread).
    std::vector<LeafResult> results;
    results.reserve(size_t(std::count_if(lattice.state.begin(), lattice.state.end(),
                                         [](uint8_t st) { return st != LeafLattice::Culled; })));
    std::vector<size_t> wave = seeds(ctx, lattice);
    while (!wave.empty()) {
        std::vector<LeafResult> waveResults = evaluateWave(ctx, lattice, wave);
        std::vector<size_t> next = nextWave(lattice, wave, waveResults);
        for (LeafResult& r : waveResults) results.push_back(std::move(r));
        wave = std::move(next);
    }
    return results;
}

} // namespace hamilton::fractal::detail
