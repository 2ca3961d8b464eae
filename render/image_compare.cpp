// Image comparison (see image_compare.h). Non-finite values (the Z channel's +inf where a pixel
// has no depth) compare equal when both images hold the same one, as idiff treats them; a NaN or
// infinity against anything else counts as an error of kNonFiniteError (1e9), far above any
// threshold (FLT_MAX would overflow OpenImageIO's sums of squares and fail the comparison).
#include "render/image_compare.h"

#include <cmath>
#include <filesystem>
#include <limits>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "solver/core/errors.h"

namespace stoke {
namespace {

using namespace OIIO;

constexpr float kNonFiniteError = 1e9f;

ImageBuf readImage(const std::string& path)
{
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw IoError(path + ": no such image file");
    ImageBuf buf(path);
    if (!buf.read(0, 0, /*force=*/true, TypeDesc::FLOAT))
        throw IoError(path + ": cannot read the image (" + buf.geterror() + ")");
    return buf;
}

}  // namespace

CompareResult compareImages(const std::string& pathA, const std::string& pathB, const CompareOptions& o)
{
    ImageBuf a = readImage(pathA), b = readImage(pathB);
    const ImageSpec &sa = a.spec(), &sb = b.spec();
    if (sa.width != sb.width || sa.height != sb.height || sa.nchannels != sb.nchannels) {
        throw IoError(pathA + " is " + std::to_string(sa.width) + "x" + std::to_string(sa.height) + " with " +
                      std::to_string(sa.nchannels) + " channels but " + pathB + " is " + std::to_string(sb.width) +
                      "x" + std::to_string(sb.height) + " with " + std::to_string(sb.nchannels) +
                      " channels: they cannot be compared");
    }
    // Matching non-finite values (Z = +inf) are replaced by 0 in both, so OIIO counts them equal.
    const int nc = sa.nchannels;
    std::vector<float> pa(size_t(sa.width) * size_t(sa.height) * size_t(nc)), pb(pa.size());
    a.get_pixels(ROI::All(), TypeDesc::FLOAT, pa.data());
    b.get_pixels(ROI::All(), TypeDesc::FLOAT, pb.data());
    for (size_t n = 0; n < pa.size(); ++n) {
        const bool fa = std::isfinite(pa[n]), fb = std::isfinite(pb[n]);
        if (!fa && !fb && (std::isnan(pa[n]) == std::isnan(pb[n])) && (std::signbit(pa[n]) == std::signbit(pb[n]))) {
            pa[n] = pb[n] = 0.f;
        } else if (fa != fb || !fa) {
            // Large but finite: OpenImageIO's RMS and PSNR sums must not overflow.
            pa[n] = 0.f;
            pb[n] = kNonFiniteError;
        }
    }
    ImageSpec flat(sa.width, sa.height, nc, TypeDesc::FLOAT);
    flat.channelnames = sa.channelnames;
    ImageBuf fa(flat, pa.data()), fb(flat, pb.data());
    const ImageBufAlgo::CompareResults r =
        ImageBufAlgo::compare(fa, fb, float(o.failThreshold), float(o.warnThreshold));
    // OpenImageIO sets r.error whenever a pixel fails the threshold; only the buffers' own errors
    // mean that the comparison could not be made.
    if (fa.has_error() || fb.has_error())
        throw IoError("cannot compare " + pathA + " and " + pathB + " (" + fa.geterror() + fb.geterror() + ")");

    CompareResult out;
    out.width = sa.width;
    out.height = sa.height;
    out.channels = nc;
    out.meanError = r.meanerror;
    out.rmsError = r.rms_error;
    out.maxError = r.maxerror;
    out.psnr = r.rms_error > 0.0 ? r.PSNR : std::numeric_limits<double>::infinity();
    out.maxX = r.maxx;
    out.maxY = r.maxy;
    out.maxChannel = r.maxc;
    out.maxChannelName = r.maxc >= 0 && r.maxc < nc ? sa.channel_name(r.maxc) : "";
    out.warnPixels = (long long)r.nwarn;
    out.failPixels = (long long)r.nfail;
    const double pixels = double(sa.width) * double(sa.height);
    out.passed = double(r.nfail) <= o.failPercent / 100.0 * pixels;
    out.warned = r.nwarn > 0;

    if (!o.diffPath.empty()) {
        ImageBuf diff = ImageBufAlgo::absdiff(fa, fb);
        diff.specmod().attribute("compression", "zip");
        if (!diff.write(o.diffPath, TypeDesc::FLOAT))
            throw IoError(o.diffPath + ": cannot write the difference image (" + diff.geterror() + ")");
    }
    return out;
}

}  // namespace stoke
