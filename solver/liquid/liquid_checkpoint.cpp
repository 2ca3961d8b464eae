#include "solver/liquid/liquid_checkpoint.h"

#include <istream>
#include <ostream>

#include "solver/core/errors.h"

namespace stoke {

void writeLiquidState(std::ostream& os, const LiquidParticles& p, const LiquidCounters& c)
{
    const uint64_t n = p.size();
    os.write(reinterpret_cast<const char*>(&n), sizeof n);
    os.write(reinterpret_cast<const char*>(&c.nextId), sizeof c.nextId);
    os.write(reinterpret_cast<const char*>(&c.volumePerParticle), sizeof c.volumePerParticle);
    os.write(reinterpret_cast<const char*>(&c.volumeParticles), sizeof c.volumeParticles);
    for (const std::vector<float>* a : p.floatArrays())
        os.write(reinterpret_cast<const char*>(a->data()), std::streamsize(n * sizeof(float)));
    os.write(reinterpret_cast<const char*>(p.id.data()), std::streamsize(n * sizeof(uint32_t)));
}

void readLiquidState(std::istream& is, const std::string& path, LiquidParticles* p, LiquidCounters* c)
{
    uint64_t n = 0;
    is.read(reinterpret_cast<char*>(&n), sizeof n);
    is.read(reinterpret_cast<char*>(&c->nextId), sizeof c->nextId);
    is.read(reinterpret_cast<char*>(&c->volumePerParticle), sizeof c->volumePerParticle);
    is.read(reinterpret_cast<char*>(&c->volumeParticles), sizeof c->volumeParticles);
    // Ids are 32-bit, so no liquid holds more than 2^32 particles.
    if (!is || n > (uint64_t(1) << 32)) throw IoError(path + ": checkpoint is truncated (liquid particles)");
    for (std::vector<float>* a : p->floatArrays()) {
        a->resize(size_t(n));
        is.read(reinterpret_cast<char*>(a->data()), std::streamsize(n * sizeof(float)));
    }
    p->id.resize(size_t(n));
    is.read(reinterpret_cast<char*>(p->id.data()), std::streamsize(n * sizeof(uint32_t)));
    if (!is) throw IoError(path + ": checkpoint is truncated (liquid particles)");
}

}  // namespace stoke
