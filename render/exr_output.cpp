// EXR and PNG output through OpenImageIO (see exr_output.h). Channel names follow OpenEXR's
// layer convention ("emission.R" is channel R of layer emission), which Nuke and Blender's
// compositor read as layers; the matrices are OIIO's standard `worldtocamera` and `worldtoNDC`,
// stored by its OpenEXR writer as the standard attributes worldToCamera and worldToNDC.
#include "render/exr_output.h"

#include <cmath>
#include <memory>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "solver/core/errors.h"
#include "solver/io/atomic_file.h"
#include "solver/io/file_writer.h"

#ifndef STOKE_VERSION
#define STOKE_VERSION "0.0.0"
#endif

namespace stoke {
namespace {

using namespace OIIO;

void writeImage(const std::string& path, const char* format, const ImageSpec& spec, TypeDesc pixelType,
                const void* pixels)
{
    // OpenImageIO encodes into memory and FileWriter writes the bytes, so a failing write keeps the
    // system's reason ("No space left on device"), which OpenImageIO's own file output drops.
    std::vector<unsigned char> bytes;
    {
        Filesystem::IOVecOutput memory(bytes);
        std::unique_ptr<ImageOutput> out = ImageOutput::create(format);
        if (!out) throw IoError(path + ": OpenImageIO has no " + format + " writer (" + OIIO::geterror() + ")");
        if (!out->set_ioproxy(&memory)) throw IoError(path + ": OpenImageIO cannot encode " + format + " in memory");
        if (!out->open(path, spec)) throw IoError(path + ": cannot write (" + out->geterror() + ")");
        if (!out->write_image(pixelType, pixels)) throw IoError(path + ": cannot write (" + out->geterror() + ")");
        if (!out->close()) throw IoError(path + ": cannot write (" + out->geterror() + ")");
    }
    writeFileAtomically(path, [&](const std::string& tmp) {
        FileWriter file(tmp);
        file.stream().write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
        file.close();
    });
}

}  // namespace

void writeFrameExr(const std::string& path, const Film& film, const Camera& camera, const ExrMetadata& meta)
{
    ImageSpec spec(film.width(), film.height(), film.exrChannelCount(), TypeDesc::HALF);
    spec.channelnames = {"R", "G", "B", "A", "Z", "emission.R", "emission.G", "emission.B",
                         "scatter.R", "scatter.G", "scatter.B"};
    if (film.hasPoints()) spec.channelnames.insert(spec.channelnames.end(), {"points.R", "points.G", "points.B"});
    spec.alpha_channel = 3;
    spec.z_channel = 4;
    spec.attribute("compression", "zip");
    spec.attribute("Software", std::string("stoke ") + STOKE_VERSION);
    const std::array<float, 16> w2c = camera.worldToCamera(), w2n = camera.worldToNdc();
    spec.attribute("worldtocamera", TypeMatrix44, w2c.data());
    spec.attribute("worldtoNDC", TypeMatrix44, w2n.data());
    spec.attribute("stoke:fov_deg", camera.fovDeg());
    const Vec3& p = camera.position();
    const Vec3& l = camera.lookAt();
    const float pos[3] = {p.x, p.y, p.z}, at[3] = {l.x, l.y, l.z};
    spec.attribute("stoke:camera_position_m", TypeDesc(TypeDesc::FLOAT, TypeDesc::VEC3, TypeDesc::POINT), pos);
    spec.attribute("stoke:camera_look_at_m", TypeDesc(TypeDesc::FLOAT, TypeDesc::VEC3, TypeDesc::POINT), at);
    spec.attribute("stoke:samples", meta.samples);
    spec.attribute("stoke:step_voxels", meta.stepVoxels);
    spec.attribute("stoke:exposure", meta.exposure);
    spec.attribute("stoke:render_time_s", float(meta.renderSeconds));
    spec.attribute("stoke:version", STOKE_VERSION);
    spec.attribute("stoke:scene", meta.scene);
    spec.attribute("stoke:frame", meta.frame);
    spec.attribute("stoke:source", meta.source);
    const std::vector<float> pixels = film.exrChannels(std::exp2(meta.exposure));
    writeImage(path, "openexr", spec, TypeDesc::FLOAT, pixels.data());
}

void writePreviewPng(const std::string& path, const Film& film, float exposure)
{
    ImageSpec spec(film.width(), film.height(), 3, TypeDesc::UINT8);
    const std::vector<unsigned char> pixels = film.previewSrgb(std::exp2(exposure));
    writeImage(path, "png", spec, TypeDesc::UINT8, pixels.data());
}

}  // namespace stoke
